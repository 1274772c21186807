// Container geometry of the phantom as distance functions: the inner cylinder
// wall, the receptacle bottom plate with its central hole, the hole tube and
// the shutter (CONTRACT.md "Container"). pour_packing projects spheres out of
// these solids; the renderer draws them; measure_overlaps checks them.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>

#include "tomodem/container.hpp"

namespace tomodem::phantom_detail {

inline Vec3 add(const Vec3& a, const Vec3& b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
inline Vec3 sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
inline Vec3 scale(const Vec3& a, double s) { return {a[0] * s, a[1] * s, a[2] * s}; }
inline double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
inline double norm(const Vec3& a) { return std::sqrt(dot(a, a)); }
inline Vec3 cross(const Vec3& a, const Vec3& b) {
    return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
inline Vec3 normalized(const Vec3& a) { return scale(a, 1.0 / norm(a)); }

// Two unit vectors completing a right-handed frame with unit w.
inline void frame_of(const Vec3& w, Vec3& e1, Vec3& e2) {
    const Vec3 t = std::abs(w[0]) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
    e1 = normalized(cross(t, w));
    e2 = cross(w, e1);
}

struct ContainerGeometry {
    Vec3 axis_point, axis;   // cylinder
    double radius = 0;
    Vec3 hole, normal;       // hole centre on the bottom plane, plane normal (up)
    double hole_radius = 0, hole_depth = 0;

    explicit ContainerGeometry(const Container& c)
        : axis_point(c.axis_point_um), axis(normalized(c.axis_dir)), radius(c.radius_um),
          hole(c.hole_center_um ? *c.hole_center_um : c.hole_center()), normal(normalized(c.bottom_normal)),
          hole_radius(c.hole_radius_um), hole_depth(c.hole_depth_um) {}

    // Distance from the cylinder axis and the outward radial unit vector.
    double axis_distance(const Vec3& p, Vec3* out_dir = nullptr) const {
        const Vec3 d = sub(p, axis_point);
        const Vec3 q = sub(d, scale(axis, dot(d, axis)));
        const double r = norm(q);
        if (out_dir) *out_dir = r > 0 ? scale(q, 1.0 / r) : Vec3{1, 0, 0};
        return r;
    }
    // Height above the bottom plane (along its normal).
    double height(const Vec3& p) const { return dot(sub(p, hole), normal); }
    // Distance from the hole tube's axis (through the hole centre along the
    // plane normal) and the outward radial unit vector.
    double tube_distance(const Vec3& p, Vec3* out_dir = nullptr) const {
        const Vec3 d = sub(p, hole);
        const Vec3 q = sub(d, scale(normal, dot(d, normal)));
        const double r = norm(q);
        if (out_dir) *out_dir = r > 0 ? scale(q, 1.0 / r) : Vec3{1, 0, 0};
        return r;
    }

    // Signed clearance of a sphere (centre p, radius r) from every solid,
    // negative when it overlaps; `push` gets the displacement that removes the
    // worst violation (zero when none).
    double clearance(const Vec3& p, double r, Vec3* push = nullptr) const {
        double worst = 1e300;
        Vec3 best{0, 0, 0};
        auto consider = [&](double clear, const Vec3& dir) {
            if (clear < worst) {
                worst = clear;
                best = scale(dir, clear < 0 ? -clear : 0.0);
            }
        };
        Vec3 er;
        const double rc = axis_distance(p, &er);
        consider(radius - r - rc, scale(er, -1.0));
        const double u = height(p);
        consider(u + hole_depth - r, normal);  // shutter
        Vec3 et;
        const double a = tube_distance(p, &et) - hole_radius;
        if (a >= 0 && u >= 0) {
            consider(u - r, normal);
        } else if (a < 0 && u >= 0) {
            const double d = std::hypot(a, u);
            const Vec3 dir = d > 0 ? add(scale(et, a / d), scale(normal, u / d)) : normal;
            consider(d - r, dir);
        } else if (a < 0 && u < 0) {
            consider(-a - r, scale(et, -1.0));
        } else if (a < -u) {  // centre inside the plate, nearer the tube wall
            consider(-a - r, scale(et, -1.0));
        } else {              // centre inside the plate, nearer its top
            consider(u - r, normal);
        }
        if (push) *push = best;
        return worst;
    }
};

}  // namespace tomodem::phantom_detail
