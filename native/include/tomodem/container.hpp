// The hourglass container: a cylinder, a receptacle bottom plane with a central
// hole, a hole tube down to a shutter (CONTRACT.md, "Container").
#pragma once

#include <array>
#include <optional>
#include <string>

namespace tomodem {

using Vec3 = std::array<double, 3>;

struct Container {
    Vec3 axis_point_um{};
    Vec3 axis_dir{0, 0, 1};       // unit, pointing up
    double radius_um = 0.0;       // inner radius
    Vec3 bottom_point_um{};
    Vec3 bottom_normal{0, 0, 1};  // unit, up into the packing
    double hole_radius_um = 0.0;  // 0 = no hole
    double hole_depth_um = 0.0;   // hole tube length down to the shutter
    std::optional<Vec3> hole_center_um;  // default: axis meets bottom plane

    // Fit diagnostics (present in fitted output).
    std::optional<double> rms_residual_um;
    std::optional<int> n_beads_used;
    std::string source;           // "beads", "image" or empty
    std::optional<double> stderr_radius_um, stderr_axis_deg, stderr_axis_um;
    std::optional<double> axis_bottom_angle_deg;

    // Where the axis meets the bottom plane, or hole_center_um when set.
    Vec3 hole_center() const;
};

}  // namespace tomodem
