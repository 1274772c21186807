// The container's glass a bead's measurement leaves out (refine.cpp's edge
// fits, segment.cpp's glass volumes of aspherical beads).
#pragma once

#include "tomodem/container.hpp"

namespace tomodem {

// The samples the container's glass blurs into: beyond the cylinder's radius
// less the margin and, where the bottom plate and hole are known, within the
// margin above the plate or of the hole tube's wall.
struct WallCut {
    Vec3 a{}, u{}, bn{}, hc{};
    double R = 0, hole_R = 0, margin = 0;
    bool plate = false;
    WallCut(const Container& c, double margin_um, bool plate_known)
        : a(c.axis_point_um), u(c.axis_dir), bn(c.bottom_normal), hc(c.hole_center()), R(c.radius_um - margin_um),
          hole_R(c.hole_radius_um - margin_um), margin(margin_um), plate(plate_known) {}
    bool excluded(double x, double y, double z) const {
        const double e[3] = {x - a[0], y - a[1], z - a[2]};
        const double t = e[0] * u[0] + e[1] * u[1] + e[2] * u[2];
        if (R <= 0 || e[0] * e[0] + e[1] * e[1] + e[2] * e[2] - t * t > R * R) return true;
        if (!plate) return false;
        const double f[3] = {x - hc[0], y - hc[1], z - hc[2]};
        const double h = f[0] * bn[0] + f[1] * bn[1] + f[2] * bn[2];  // height over the plate (hc lies on it)
        if (h >= margin) return false;
        // Below the plate's margin only the hole is open, less the tube's margin.
        return hole_R <= 0 || f[0] * f[0] + f[1] * f[1] + f[2] * f[2] - h * h > hole_R * hole_R;
    }
};

}  // namespace tomodem
