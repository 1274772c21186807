#include <cmath>

#include "dem/walls.hpp"
#include "tomodem/error.hpp"

namespace tomodem::dem {

namespace {

V3 unit(const V3& v, const char* where, const char* key) {
    const double n = norm(v);
    if (!(n > 0.0) || !std::isfinite(n)) {
        throw InvalidInput(std::string(where) + ": container key " + key + " must be a non-zero finite vector");
    }
    return (1.0 / n) * v;
}

V3 um(const V3& v) { return 1e-6 * v; }

// Any unit vector perpendicular to n.
V3 perpendicular(const V3& n) {
    const V3 t = std::abs(n[0]) < 0.9 ? V3{1, 0, 0} : V3{0, 1, 0};
    const V3 p = cross(n, t);
    return (1.0 / norm(p)) * p;
}

}  // namespace

Walls::Walls(const Container& c, const char* where)
    : axis_point_(um(c.axis_point_um)),
      axis_dir_(unit(c.axis_dir, where, "axis_dir")),
      normal_(unit(c.bottom_normal, where, "bottom_normal")),
      radius_(1e-6 * c.radius_um),
      hole_radius_(1e-6 * c.hole_radius_um),
      depth_(1e-6 * c.hole_depth_um) {
    const std::string w(where);
    if (!(radius_ > 0.0) || !std::isfinite(radius_)) throw InvalidInput(w + ": container radius_um must be positive and finite");
    if (!(hole_radius_ >= 0.0) || !(hole_radius_ < radius_)) {
        throw InvalidInput(w + ": container hole_radius_um must be in [0, radius_um)");
    }
    if (!(depth_ >= 0.0) || !std::isfinite(depth_)) throw InvalidInput(w + ": container hole_depth_um must be >= 0 and finite");
    for (double v : c.axis_point_um) if (!std::isfinite(v)) throw InvalidInput(w + ": container axis_point_um must be finite");
    for (double v : c.bottom_point_um) if (!std::isfinite(v)) throw InvalidInput(w + ": container bottom_point_um must be finite");
    if (c.hole_center_um) {
        for (double v : *c.hole_center_um) if (!std::isfinite(v)) throw InvalidInput(w + ": container hole_center_um must be finite");
        hole_centre_ = um(*c.hole_center_um);
    } else {
        const double den = dot(axis_dir_, normal_);
        if (std::abs(den) < 1e-6) throw InvalidInput(w + ": container axis_dir is parallel to the bottom plane");
        const double s = dot(um(c.bottom_point_um) - axis_point_, normal_) / den;
        hole_centre_ = axis_point_ + s * axis_dir_;
    }
    // The hole centre must lie in the bottom plane.
    const double off = dot(hole_centre_ - um(c.bottom_point_um), normal_);
    hole_centre_ = hole_centre_ - off * normal_;
}

// The in-plane direction from the hole centre to a bead, or a fixed one on the axis.
V3 Walls::radial_unit(const V3& radial, double rho) const {
    return rho > 1e-9 * hole_radius_ ? (1.0 / rho) * radial : perpendicular(normal_);
}

WallContact Walls::contact(int wall, const V3& x, double r) const {
    WallContact wc;
    switch (wall) {
        case kCylinder: {
            const V3 rel = x - axis_point_;
            const V3 radial = rel - dot(rel, axis_dir_) * axis_dir_;
            const double rho = norm(radial);
            wc.overlap = rho + r - radius_;
            wc.normal = rho > 0.0 ? (-1.0 / rho) * radial : perpendicular(axis_dir_);
            wc.curvature = rho > 0.0 ? 1.0 / rho : 0.0;
            wc.along = axis_dir_;
            return wc;
        }
        case kBottom: {
            const V3 rel = x - hole_centre_;
            const double h = dot(rel, normal_);
            const V3 radial = rel - h * normal_;
            const double rho = norm(radial);
            if (hole_radius_ <= 0.0 || rho >= hole_radius_) {  // the plane
                wc.overlap = r - h;
                wc.normal = normal_;
            } else if (h >= 0.0) {  // the hole's edge circle, nearest point
                const V3 q = hole_centre_ + hole_radius_ * radial_unit(radial, rho);
                const V3 d = x - q;
                const double dist = norm(d);
                wc.overlap = r - dist;
                wc.normal = dist > 0.0 ? (1.0 / dist) * d : normal_;
                wc.curvature = dist > 0.0 ? -1.0 / dist : 0.0;
            } else {  // inside the hole tube
                wc.overlap = rho + r - hole_radius_;
                wc.normal = rho > 0.0 ? (-1.0 / rho) * radial : perpendicular(normal_);
                wc.curvature = rho > 0.0 ? 1.0 / rho : 0.0;
                wc.along = normal_;
            }
            return wc;
        }
        case kRimFar: {
            const V3 rel = x - hole_centre_;
            const double h = dot(rel, normal_);
            const V3 radial = rel - h * normal_;
            const double rho = norm(radial);
            if (hole_radius_ <= 0.0 || rho >= hole_radius_ || h < 0.0) return wc;  // no contact
            const V3 q = hole_centre_ - hole_radius_ * radial_unit(radial, rho);
            const V3 d = x - q;
            const double dist = norm(d);
            wc.overlap = r - dist;
            wc.normal = dist > 0.0 ? (1.0 / dist) * d : normal_;
            wc.curvature = dist > 0.0 ? -1.0 / dist : 0.0;
            return wc;
        }
        case kShutter: {
            wc.overlap = r - (height(x) + depth_);
            wc.normal = normal_;
            return wc;
        }
        default:
            return wc;
    }
}

const char* Walls::outside_reason(const V3& x) const {
    const V3 rel = x - axis_point_;
    const V3 radial = rel - dot(rel, axis_dir_) * axis_dir_;
    if (norm(radial) > radius_) return "is farther from the axis than the cylinder radius";
    const V3 relh = x - hole_centre_;
    const double h = dot(relh, normal_);
    if (h >= 0.0) return nullptr;
    const double rho = norm(relh - h * normal_);
    if (rho >= hole_radius_) return "lies below the bottom plane outside the hole";
    if (h < -depth_) return "lies below the shutter level";
    return nullptr;
}

}  // namespace tomodem::dem
