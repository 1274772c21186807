// Test bead lists of known container geometry: random non-overlapping beads
// that touch a known (tilted) cylinder wall exactly, rest exactly on a known
// bottom plane, sit in a known hole tube touching its wall, and fill the inside
// loosely (random sequential addition). Built here so the container tests do
// not depend on the phantom generator.
#pragma once

#include <cmath>
#include <random>
#include <vector>

#include "tomodem/beads.hpp"
#include "tomodem/container.hpp"
#include "tomodem/eigen.hpp"

namespace tomodem::test {

using Eigen::Vector3d;

inline Vector3d ev(const Vec3& v) { return {v[0], v[1], v[2]}; }
inline Vec3 av(const Vector3d& v) { return {v.x(), v.y(), v.z()}; }

inline void perp_frame(const Vector3d& u, Vector3d& e1, Vector3d& e2) {
    const Vector3d h = std::fabs(u.x()) < 0.9 ? Vector3d(1, 0, 0) : Vector3d(0, 1, 0);
    e1 = h.cross(u).normalized();
    e2 = u.cross(e1);
}

// Unit vector tilted from +z by `deg` towards azimuth `az_deg`.
inline Vector3d tilted(double deg, double az_deg) {
    const double t = deg * M_PI / 180, a = az_deg * M_PI / 180;
    return {std::sin(t) * std::cos(a), std::sin(t) * std::sin(a), std::cos(t)};
}

struct Geometry {
    Vector3d hole_centre{3100, 2950, 400};  // axis meets the bottom plane here
    Vector3d axis = Vector3d(0, 0, 1);
    Vector3d normal = Vector3d(0, 0, 1);
    double radius = 3000;
    double hole_radius = 750;
    double hole_depth = 1000;
};

struct PackingSpec {
    int n_wall = 300, n_inner = 300, n_bottom = 40, n_tube = 6;
    double r_mean = 275, r_sd = 27;
    double height = 8000;  // along the axis above the bottom
    double wall_arc_deg = 360;  // wall beads only within this arc (from azimuth 0)
    unsigned seed = 1;
};

struct Packing {
    BeadList beads;
    std::vector<int> kind;  // 0 wall, 1 inner, 2 bottom, 3 tube, 4 false detection
};

class PackingBuilder {
public:
    PackingBuilder(const Geometry& g, const PackingSpec& s) : g_(g), s_(s), rng_(s.seed) {
        perp_frame(g_.axis, e1_, e2_);
        perp_frame(g_.normal, f1_, f2_);
    }

    Packing build() {
        Packing p;
        add(p, 0, s_.n_wall);
        add(p, 3, s_.n_tube);
        add(p, 2, s_.n_bottom);
        add(p, 1, s_.n_inner);
        return p;
    }

    double uniform(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng_); }
    double normal(double sd) { return std::normal_distribution<double>(0.0, sd)(rng_); }
    std::mt19937_64& rng() { return rng_; }

    // Signed gap to the wall d + r - R (negative inside).
    double wall_excess(const Vector3d& c, double r) const {
        const Vector3d v = c - g_.hole_centre;
        return (v - v.dot(g_.axis) * g_.axis).norm() + r - g_.radius;
    }
    double height_over_bottom(const Vector3d& c) const { return (c - g_.hole_centre).dot(g_.normal); }

    Vector3d wall_point(double t, double phi_deg, double dist) const {
        const double a = phi_deg * M_PI / 180;
        return g_.hole_centre + t * g_.axis + dist * (std::cos(a) * e1_ + std::sin(a) * e2_);
    }

private:
    double radius() {
        const double r = s_.r_mean + normal(s_.r_sd);
        return std::clamp(r, 0.7 * s_.r_mean, 1.3 * s_.r_mean);
    }

    bool free_of(const Packing& p, const Vector3d& c, double r) const {
        for (const auto& b : p.beads) {
            if ((ev(b.centre_um) - c).norm() < b.radius_um + r + 1e-6) return false;
        }
        return true;
    }

    void add(Packing& p, int kind, int count) {
        const double tilt_margin = g_.radius * std::tan(std::acos(std::min(1.0, g_.axis.dot(g_.normal)))) + 2;
        for (int added = 0, tries = 0; added < count && tries < 200000; ++tries) {
            const double r = radius();
            Vector3d c;
            if (kind == 0) {
                c = wall_point(uniform(r + tilt_margin, s_.height), uniform(0, s_.wall_arc_deg), g_.radius - r);
            } else if (kind == 1) {
                const double rho = (g_.radius - r - 0.3 * r) * std::sqrt(uniform(0, 1));
                c = wall_point(uniform(r + tilt_margin + 1.2 * r, s_.height), uniform(0, 360), rho);
            } else if (kind == 2) {
                const double rho = std::sqrt(uniform(std::pow(g_.hole_radius + r, 2), std::pow(g_.radius - r, 2)));
                const double a = uniform(0, 2 * M_PI);
                c = g_.hole_centre + rho * (std::cos(a) * f1_ + std::sin(a) * f2_) + r * g_.normal;
                if (wall_excess(c, r) > -0.5) continue;
            } else {
                if (r >= g_.hole_radius) continue;
                const double a = uniform(0, 2 * M_PI);
                c = g_.hole_centre + (g_.hole_radius - r) * (std::cos(a) * f1_ + std::sin(a) * f2_) -
                    uniform(r, g_.hole_depth - r) * g_.normal;
            }
            if (kind != 3 && height_over_bottom(c) < r - 1e-9) continue;
            if (kind != 0 && kind != 3 && wall_excess(c, r) > 0) continue;
            if (!free_of(p, c, r)) continue;
            Bead b;
            b.id = std::int64_t(p.beads.size()) + 1;
            b.centre_um = av(c);
            b.radius_um = r;
            p.beads.push_back(b);
            p.kind.push_back(kind);
            ++added;
        }
    }

    Geometry g_;
    PackingSpec s_;
    std::mt19937_64 rng_;
    Vector3d e1_, e2_, f1_, f2_;
};

// 1% noise: radius and each centre coordinate get N(0, (0.01 r)^2).
inline void add_noise(Packing& p, PackingBuilder& rnd, double rel = 0.01) {
    for (auto& b : p.beads) {
        const double s = rel * b.radius_um;
        for (auto& x : b.centre_um) x += rnd.normal(s);
        b.radius_um += rnd.normal(s);
    }
}

// Replaces `fraction` of the beads by false detections: half just outside the
// wall (d + r - R between 10 um and 1.5 r), half deep inside the packing.
inline void add_false_detections(Packing& p, PackingBuilder& rnd, const Geometry& g, const PackingSpec& s,
                                 double fraction) {
    const int n_false = int(std::lround(fraction * double(p.beads.size())));
    for (int k = 0; k < n_false; ++k) {
        // Replace beads spread over the list, never the tube beads.
        std::size_t idx = (std::size_t(k) * 7919u + 13u) % p.beads.size();
        while (p.kind[idx] == 3 || p.kind[idx] == 4) idx = (idx + 1) % p.beads.size();
        Bead& b = p.beads[idx];
        const double r = s.r_mean * rnd.uniform(0.8, 1.2);
        const double t = rnd.uniform(2 * s.r_mean, s.height);
        const double dist = (k % 2 == 0) ? g.radius - r + rnd.uniform(10, 1.5 * s.r_mean)
                                         : rnd.uniform(0, g.radius - 3 * s.r_mean);
        b.centre_um = av(rnd.wall_point(t, rnd.uniform(0, 360), dist));
        b.radius_um = r;
        p.kind[idx] = 4;
    }
}

}  // namespace tomodem::test
