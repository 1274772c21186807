// The hourglass walls in SI units (docs/dem.md, "Walls"): the possibly tilted
// cylinder; the bottom surface, which is the bottom plane outside the hole,
// the hole's edge circle (closest point on the circle, a torus of zero tube
// radius) for a centre above the plane inside the hole, and the hole tube
// (a cylinder of the hole radius down to the shutter level) for a centre
// below it; and the shutter, a plane at the hole depth, while the hole is closed.
#pragma once

#include <array>
#include <cmath>

#include "tomodem/container.hpp"

namespace tomodem::dem {

using V3 = std::array<double, 3>;

inline V3 operator+(const V3& a, const V3& b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
inline V3 operator-(const V3& a, const V3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
inline V3 operator*(double s, const V3& a) { return {s * a[0], s * a[1], s * a[2]}; }
inline double dot(const V3& a, const V3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
inline V3 cross(const V3& a, const V3& b) {
    return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
inline double norm(const V3& a) { return std::sqrt(dot(a, a)); }

// kRimFar: a bead above the hole also touches the far side of the edge circle
// when it is wider than the hole, so the edge holds it by the two points of
// the circle in its meridian plane (nearest and farthest), not by one point
// that would push it across the axis and back at every step.
enum Wall : int { kCylinder = 0, kBottom = 1, kShutter = 2, kRimFar = 3, kWallCount = 4 };

// Overlap (m, > 0 touching; a negative value is the gap) and unit normal
// pointing from the wall into the bead.
// curvature: the overlap's acceleration from the bead's tangential motion
// along the curved wall is curvature * |v_t|^2 (v_t: the velocity component
// normal to `along` and to the normal): 1/rho for the inside of a cylinder,
// -1/distance for the hole's edge circle, 0 for a plane.
struct WallContact {
    double overlap = -1e300;
    V3 normal{0, 0, 1};
    double curvature = 0.0;
    V3 along{0, 0, 0};  // cylinder axis; zero for the edge circle and planes
};

class Walls {
public:
    // Converts from micrometres; throws InvalidInput naming the key for a
    // degenerate container (zero axis or normal, non-positive radius, hole
    // wider than the cylinder).
    explicit Walls(const Container& c, const char* where);

    WallContact contact(int wall, const V3& x, double r) const;

    // Height of a centre above the bottom plane along its normal (m).
    double height(const V3& x) const { return dot(x - hole_centre_, normal_); }
    // Why a centre lies outside the container, or nullptr when inside.
    const char* outside_reason(const V3& x) const;

    double hole_depth() const { return depth_; }
    const V3& hole_centre() const { return hole_centre_; }
    const V3& axis_point() const { return axis_point_; }
    const V3& axis_dir() const { return axis_dir_; }
    double hole_radius() const { return hole_radius_; }
    const V3& bottom_normal() const { return normal_; }
    double radius() const { return radius_; }

private:
    V3 radial_unit(const V3& radial, double rho) const;

    V3 axis_point_, axis_dir_, normal_, hole_centre_;
    double radius_, hole_radius_, depth_;
};

}  // namespace tomodem::dem
