// Container geometry that every concern needs (the type itself is plain data).
#include "tomodem/container.hpp"

#include <cmath>

namespace tomodem {

Vec3 Container::hole_center() const {
    if (hole_center_um) return *hole_center_um;
    // Where the axis line p + t d meets the plane n.(x - b) = 0.
    const auto dot = [](const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; };
    const double denom = dot(bottom_normal, axis_dir);
    if (std::fabs(denom) < 1e-12) return bottom_point_um;  // axis parallel to the plane: no meeting point
    const Vec3 pb{bottom_point_um[0] - axis_point_um[0], bottom_point_um[1] - axis_point_um[1],
                  bottom_point_um[2] - axis_point_um[2]};
    const double t = dot(bottom_normal, pb) / denom;
    return {axis_point_um[0] + t * axis_dir[0], axis_point_um[1] + t * axis_dir[1], axis_point_um[2] + t * axis_dir[2]};
}

}  // namespace tomodem
