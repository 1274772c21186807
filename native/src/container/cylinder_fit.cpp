// Cylinder, bottom plane and hole fits of a bead list (Tsukahara et al. 2008,
// Sec. III C, eq. 3). See tomodem/container_fit.hpp for the method.
#include <algorithm>
#include <cmath>
#include <numeric>

#include "container/robust_fit.hpp"
#include "tomodem/container_fit.hpp"
#include "tomodem/eigen.hpp"
#include "tomodem/error.hpp"

namespace tomodem {

namespace {

using Eigen::Vector3d;
constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = 180.0 / kPi;

Vector3d ev(const Vec3& v) { return {v[0], v[1], v[2]}; }
Vec3 av(const Vector3d& v) { return {v.x(), v.y(), v.z()}; }

// An orthonormal pair perpendicular to unit u, chosen deterministically.
void frame_of(const Vector3d& u, Vector3d& e1, Vector3d& e2) {
    const Vector3d h = std::fabs(u.x()) <= std::fabs(u.y()) && std::fabs(u.x()) <= std::fabs(u.z())
                           ? Vector3d(1, 0, 0)
                           : (std::fabs(u.y()) <= std::fabs(u.z()) ? Vector3d(0, 1, 0) : Vector3d(0, 0, 1));
    e1 = h.cross(u).normalized();
    e2 = u.cross(e1);
}

Vector3d upward(Vector3d u) {
    u.normalize();
    if (u.z() < 0 || (u.z() == 0 && (u.y() < 0 || (u.y() == 0 && u.x() < 0)))) u = -u;
    return u;
}

struct AxisState {
    Vector3d q, u, e1, e2;
    double r = 0;
};

AxisState make_axis(const Vector3d& q, const Vector3d& u, double r) {
    AxisState s;
    s.q = q;
    s.u = u.normalized();
    frame_of(s.u, s.e1, s.e2);
    s.r = r;
    return s;
}

Vector3d weighted_centroid(const std::vector<Vec3>& p, const std::vector<double>& w) {
    Vector3d c = Vector3d::Zero();
    double ws = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
        if (w[i] <= 0) continue;
        c += w[i] * ev(p[i]);
        ws += w[i];
    }
    if (ws <= 0) {
        for (const auto& x : p) c += ev(x);
        return c / double(std::max<std::size_t>(p.size(), 1));
    }
    return c / ws;
}

// Eq. (3): e_i = d(p_i, axis) + o_i - R; parameters (dx, dy, a, b, dR): the axis
// point moved by dx e1 + dy e2, the direction u + a e1 + b e2 normalised.
struct CylinderModel {
    using State = AxisState;
    static constexpr int P = 5;
    const std::vector<Vec3>& p;
    const std::vector<double>& o;
    std::size_t size() const { return p.size(); }
    double residual(const State& s, std::size_t i, double* j) const {
        const Vector3d v = ev(p[i]) - s.q;
        const double t = v.dot(s.u);
        const Vector3d w = v - t * s.u;
        const double d = w.norm();
        if (j) {
            const Vector3d n = d > 0 ? Vector3d(w / d) : s.e1;
            const double n1 = n.dot(s.e1), n2 = n.dot(s.e2);
            j[0] = -n1;
            j[1] = -n2;
            j[2] = -t * n1;
            j[3] = -t * n2;
            j[4] = -1;
        }
        return d + o[i] - s.r;
    }
    State step(const State& s, const Eigen::Matrix<double, 5, 1>& d) const {
        return make_axis(s.q + d[0] * s.e1 + d[1] * s.e2, s.u + d[2] * s.e1 + d[3] * s.e2, s.r + d[4]);
    }
    State recentre(const State& s, const std::vector<double>& w) const {
        const Vector3d g = weighted_centroid(p, w);
        State r = s;
        r.q = s.q + (g - s.q).dot(s.u) * s.u;
        return r;
    }
};

// The same with the direction fixed (the hole tube along the bottom normal).
struct TubeModel {
    using State = AxisState;
    static constexpr int P = 3;
    const std::vector<Vec3>& p;
    const std::vector<double>& o;
    std::size_t size() const { return p.size(); }
    double residual(const State& s, std::size_t i, double* j) const {
        const Vector3d v = ev(p[i]) - s.q;
        const Vector3d w = v - v.dot(s.u) * s.u;
        const double d = w.norm();
        if (j) {
            const Vector3d n = d > 0 ? Vector3d(w / d) : s.e1;
            j[0] = -n.dot(s.e1);
            j[1] = -n.dot(s.e2);
            j[2] = -1;
        }
        return d + o[i] - s.r;
    }
    State step(const State& s, const Eigen::Matrix<double, 3, 1>& d) const {
        State r = s;
        r.q = s.q + d[0] * s.e1 + d[1] * s.e2;
        r.r = s.r + d[2];
        return r;
    }
    State recentre(const State& s, const std::vector<double>&) const { return s; }
};

// Beads resting on the plane n.(x - b) = 0: e_i = n.(c_i - b) - r_i;
// parameters (db, a, c): b moved by db n, n tilted to n + a f1 + c f2.
struct PlaneState {
    Vector3d b, n, f1, f2;
};
PlaneState make_plane(const Vector3d& b, const Vector3d& n) {
    PlaneState s;
    s.b = b;
    s.n = n.normalized();
    frame_of(s.n, s.f1, s.f2);
    return s;
}
struct PlaneModel {
    using State = PlaneState;
    static constexpr int P = 3;
    const std::vector<Vec3>& p;
    const std::vector<double>& o;
    std::size_t size() const { return p.size(); }
    double residual(const State& s, std::size_t i, double* j) const {
        const Vector3d v = ev(p[i]) - s.b;
        if (j) {
            j[0] = -1;
            j[1] = v.dot(s.f1);
            j[2] = v.dot(s.f2);
        }
        return v.dot(s.n) - o[i];
    }
    State step(const State& s, const Eigen::Matrix<double, 3, 1>& d) const {
        return make_plane(s.b + d[0] * s.n, s.n + d[1] * s.f1 + d[2] * s.f2);
    }
    State recentre(const State& s, const std::vector<double>& w) const {
        const Vector3d g = weighted_centroid(p, w);
        State r = s;
        r.b = g - (g - s.b).dot(s.n) * s.n;
        return r;
    }
};

// Centre of the densest window of width `width` among v restricted to the
// upper (upper = true) or lower half of the sorted values: where a layer of
// beads touching a surface piles up.
double densest_window(std::vector<double> v, double width, bool upper) {
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    const std::size_t lo = upper ? n / 2 : 0, hi = upper ? n : (n + 1) / 2;
    std::size_t best_i = lo, best_count = 0;
    std::size_t k = lo;
    for (std::size_t i = lo; i < hi; ++i) {
        if (k < i) k = i;
        while (k + 1 < n && v[k + 1] - v[i] <= width) ++k;
        const std::size_t count = k - i + 1;
        if (count > best_count) {
            best_count = count;
            best_i = i;
        }
    }
    std::size_t j = best_i;
    while (j + 1 < n && v[j + 1] - v[best_i] <= width) ++j;
    return 0.5 * (v[best_i] + v[j]);  // midpoint of the window's extent
}

void check_points(const std::vector<Vec3>& p, const std::vector<double>& o, const char* what) {
    if (p.size() != o.size()) throw InvalidInput(std::string(what) + ": points and offsets differ in count");
    for (std::size_t i = 0; i < p.size(); ++i) {
        if (!std::isfinite(p[i][0]) || !std::isfinite(p[i][1]) || !std::isfinite(p[i][2]) || !std::isfinite(o[i])) {
            throw InvalidInput(std::string(what) + ": point " + std::to_string(i + 1) + " is not finite");
        }
    }
}

double median_radius(const BeadList& beads) {
    std::vector<double> r;
    r.reserve(beads.size());
    for (const auto& b : beads) r.push_back(b.radius_um);
    return detail::median_of(r);
}

void split_beads(const BeadList& beads, std::vector<Vec3>& p, std::vector<double>& o) {
    p.clear();
    o.clear();
    for (const auto& b : beads) {
        if (!(b.radius_um > 0) || !std::isfinite(b.radius_um)) {
            throw InvalidInput("bead " + std::to_string(b.id) + ": radius " + std::to_string(b.radius_um) +
                               " is not a positive number");
        }
        p.push_back(b.centre_um);
        o.push_back(b.radius_um);
    }
}

}  // namespace

double angle_between_deg(const Vec3& a, const Vec3& b) {
    const Vector3d x = ev(a).normalized(), y = ev(b).normalized();
    // atan2 of |x cross y| and |x.y| is accurate for tiny angles, where acos is not.
    return std::atan2(x.cross(y).norm(), std::fabs(x.dot(y))) * kDeg;
}

double axis_offset_um(const Vec3& pa, const Vec3& da, const Vec3& pb, const Vec3& db, const Vec3& at) {
    const Vector3d ua = ev(da).normalized(), ub = ev(db).normalized();
    const Vector3d a = ev(pa) + (ev(at) - ev(pa)).dot(ua) * ua;  // point of line a nearest `at`
    const Vector3d v = a - ev(pb);
    return (v - v.dot(ub) * ub).norm();
}

CylinderFit fit_cylinder_points(const std::vector<Vec3>& points, const std::vector<double>& offsets,
                                double scale_um, const CylinderFitOptions& opt) {
    check_points(points, offsets, "cylinder fit");
    if (!(scale_um > 0) || !std::isfinite(scale_um)) throw InvalidInput("cylinder fit: length scale must be positive");
    const std::size_t n = points.size();
    if (n < 6) {
        throw InvalidInput("cylinder fit: " + std::to_string(n) +
                           " beads given; at least 6 are needed for the 5 unknowns (axis point, direction, radius)");
    }
    const Vector3d dir0 = ev(opt.initial_dir);
    if (!(dir0.norm() > 0) || !dir0.allFinite()) throw InvalidInput("cylinder fit: initial direction is a zero vector");
    Vector3d q0 = Vector3d::Zero();
    if (opt.initial_point_um) {
        q0 = ev(*opt.initial_point_um);
    } else {
        for (const auto& x : points) q0 += ev(x);
        q0 /= double(n);
    }
    AxisState s = make_axis(q0, upward(dir0), 0.0);
    CylinderModel model{points, offsets};
    if (opt.initial_radius_um) {
        s.r = *opt.initial_radius_um;
    } else {
        std::vector<double> sv(n);
        for (std::size_t i = 0; i < n; ++i) sv[i] = model.residual(s, i, nullptr);  // d + o with R = 0
        s.r = densest_window(sv, 0.5 * scale_um, true);
    }

    detail::RobustOptions ro;
    ro.scale = scale_um;
    ro.first_tolerance = opt.gap_tolerance_um > 0 ? std::max(opt.gap_tolerance_um, scale_um) : scale_um;
    ro.user_tolerance = opt.gap_tolerance_um;
    ro.max_rounds = std::max(2, opt.max_selection_rounds);
    ro.min_points = 6;
    ro.what = "cylinder fit";
    ro.robust = opt.robust;
    auto res = detail::RobustFitter<CylinderModel>(model, ro).run(s);

    CylinderFit f;
    AxisState st = res.state;
    const Vector3d u = upward(st.u);
    f.axis_dir = av(u);
    f.axis_point_um = av(st.q);
    f.radius_um = st.r;
    f.residuals_um = res.residuals;
    f.weights = res.weights;
    f.n_used = res.n_used;
    f.sigma_um = res.sigma;
    f.iterations = res.iterations;
    double ss = 0;
    std::vector<double> angles;
    double tmin = 1e300, tmax = -1e300;
    for (std::size_t i = 0; i < n; ++i) {
        if (res.weights[i] <= 0) continue;
        ss += res.residuals[i] * res.residuals[i];
        const Vector3d v = ev(points[i]) - st.q;
        const double t = v.dot(st.u);
        tmin = std::min(tmin, t);
        tmax = std::max(tmax, t);
        angles.push_back(std::atan2(v.dot(st.e2), v.dot(st.e1)) * kDeg);
    }
    f.rms_residual_um = f.n_used > 0 ? std::sqrt(ss / f.n_used) : 0.0;
    f.axial_extent_um = f.n_used > 0 ? tmax - tmin : 0.0;
    std::sort(angles.begin(), angles.end());
    double gap = angles.empty() ? 360.0 : 360.0 - (angles.back() - angles.front());
    for (std::size_t i = 1; i < angles.size(); ++i) gap = std::max(gap, angles[i] - angles[i - 1]);
    f.largest_empty_arc_deg = gap;

    // Covariance s^2 (J^T W J)^-1 of (dx, dy, a, b, R) at the re-centred solution.
    if (res.normal_ok) {
        const Eigen::Matrix<double, 5, 5> cov = res.s2 * res.normal.inverse();
        f.stderr_axis_um = std::sqrt(std::max(0.0, cov(0, 0) + cov(1, 1)));
        f.stderr_axis_deg = std::sqrt(std::max(0.0, cov(2, 2) + cov(3, 3))) * kDeg;
        f.stderr_radius_um = std::sqrt(std::max(0.0, cov(4, 4)));
    }
    std::string why;
    if (!res.normal_ok) why = "the normal equations are singular";
    if (f.largest_empty_arc_deg > 180.0) {
        char b[200];
        std::snprintf(b, sizeof b,
                      "the wall beads leave an empty arc of %.0f deg (all on one side of the axis): "
                      "axis position and radius are ill-determined",
                      f.largest_empty_arc_deg);
        why += (why.empty() ? "" : "; ") + std::string(b);
    }
    if (f.axial_extent_um < 2.0 * scale_um) {
        char b[200];
        std::snprintf(b, sizeof b,
                      "the wall beads span only %.0f um along the axis (less than two bead radii): "
                      "the axis direction is ill-determined",
                      f.axial_extent_um);
        why += (why.empty() ? "" : "; ") + std::string(b);
    }
    f.ill_conditioned = !why.empty();
    f.warning = why;
    return f;
}

CylinderFit fit_cylinder(const BeadList& beads, const CylinderFitOptions& opt) {
    if (beads.size() < 6) {
        throw InvalidInput("cylinder fit: " + std::to_string(beads.size()) +
                           " beads given; at least 6 are needed for the 5 unknowns (axis point, direction, radius)");
    }
    std::vector<Vec3> p;
    std::vector<double> o;
    split_beads(beads, p, o);
    return fit_cylinder_points(p, o, median_radius(beads), opt);
}

PlaneFit fit_bottom_plane(const BeadList& beads, const Vec3& initial_normal, double gap_tolerance_um,
                          const std::optional<HoleFit>& hole) {
    std::vector<Vec3> p;
    std::vector<double> o;
    split_beads(beads, p, o);
    const double scale = median_radius(beads);
    Vector3d n0 = upward(ev(initial_normal));
    // Beads over the hole rest on its rim, not on the plane: leave them out.
    std::vector<std::size_t> keep;
    for (std::size_t i = 0; i < p.size(); ++i) {
        if (hole && hole->radius_um > 0) {
            const Vector3d v = ev(p[i]) - ev(hole->center_um);
            const double rho = (v - v.dot(n0) * n0).norm();
            if (rho < hole->radius_um + 0.1 * o[i]) continue;
        }
        keep.push_back(i);
    }
    std::vector<Vec3> pk;
    std::vector<double> ok;
    for (auto i : keep) {
        pk.push_back(p[i]);
        ok.push_back(o[i]);
    }
    if (pk.size() < 4) {
        throw InvalidInput("bottom plane fit: " + std::to_string(pk.size()) +
                           " beads available; at least 4 are needed for the 3 unknowns");
    }
    std::vector<double> h(pk.size());
    for (std::size_t i = 0; i < pk.size(); ++i) h[i] = n0.dot(ev(pk[i])) - ok[i];
    const double d0 = densest_window(h, 0.5 * scale, false);
    PlaneModel model{pk, ok};
    PlaneState s = make_plane(d0 * n0, n0);
    detail::RobustOptions ro;
    ro.scale = scale;
    ro.first_tolerance = std::max(gap_tolerance_um, 0.5 * scale);
    ro.user_tolerance = gap_tolerance_um;
    ro.min_points = 4;
    ro.what = "bottom plane fit";
    auto res = detail::RobustFitter<PlaneModel>(model, ro).run(s);

    PlaneFit f;
    PlaneState st = res.state;
    Vector3d n = st.n;
    if (n.dot(n0) < 0) n = -n;
    f.normal = av(n);
    f.point_um = av(st.b);
    f.sigma_um = res.sigma;
    f.n_used = res.n_used;
    f.residuals_um.assign(p.size(), std::nan(""));
    f.weights.assign(p.size(), 0.0);
    double ss = 0;
    for (std::size_t k = 0; k < keep.size(); ++k) {
        f.residuals_um[keep[k]] = res.residuals[k];
        f.weights[keep[k]] = res.weights[k];
        if (res.weights[k] > 0) ss += res.residuals[k] * res.residuals[k];
    }
    // Beads left out over the hole get their residual too (for tables).
    for (std::size_t i = 0; i < p.size(); ++i) {
        if (std::isnan(f.residuals_um[i])) f.residuals_um[i] = (ev(p[i]) - st.b).dot(n) - o[i];
    }
    f.rms_residual_um = f.n_used > 0 ? std::sqrt(ss / f.n_used) : 0.0;
    if (res.normal_ok) {
        const Eigen::Matrix3d cov = res.s2 * res.normal.inverse();
        f.stderr_offset_um = std::sqrt(std::max(0.0, cov(0, 0)));
        f.stderr_angle_deg = std::sqrt(std::max(0.0, cov(1, 1) + cov(2, 2))) * kDeg;
    }
    return f;
}

HoleFit fit_hole(const BeadList& beads, const CylinderFit& cyl, const PlaneFit& plane) {
    const Vector3d n = ev(plane.normal).normalized();
    const Vector3d b = ev(plane.point_um);
    HoleFit h;
    // Default centre: where the cylinder axis meets the plane.
    const Vector3d q = ev(cyl.axis_point_um), u = ev(cyl.axis_dir).normalized();
    const double denom = n.dot(u);
    const Vector3d c0 = std::fabs(denom) > 1e-9 ? Vector3d(q + (n.dot(b - q) / denom) * u) : b;
    std::vector<Vec3> p;
    std::vector<double> o;
    for (const auto& bead : beads) {
        const double height = n.dot(ev(bead.centre_um) - b);
        if (height >= 0) continue;  // centre below the bottom plane: in the hole tube
        p.push_back(bead.centre_um);
        o.push_back(bead.radius_um);
        h.depth_um = std::max(h.depth_um, -height + bead.radius_um);
    }
    h.n_beads_inside = int(p.size());
    h.center_um = av(c0);
    auto lower_bound_radius = [&](const Vector3d& c) {
        double r = 0;
        for (std::size_t i = 0; i < p.size(); ++i) {
            const Vector3d v = ev(p[i]) - c;
            r = std::max(r, (v - v.dot(n) * n).norm() + o[i]);
        }
        return r;
    };
    if (p.size() >= 4) {
        AxisState s = make_axis(c0, n, 0.0);
        TubeModel model{p, o};
        s.r = lower_bound_radius(c0);
        detail::RobustOptions ro;
        std::vector<double> r(o);
        ro.scale = detail::median_of(r);
        ro.first_tolerance = ro.scale;
        ro.min_points = 4;
        ro.max_rounds = 6;
        ro.what = "hole fit";
        try {
            auto res = detail::RobustFitter<TubeModel>(model, ro).run(s);
            // Accept only a fit whose beads surround the tube axis.
            std::vector<double> ang;
            double ss = 0;
            for (std::size_t i = 0; i < p.size(); ++i) {
                if (res.weights[i] <= 0) continue;
                const Vector3d v = ev(p[i]) - res.state.q;
                ang.push_back(std::atan2(v.dot(res.state.e2), v.dot(res.state.e1)) * kDeg);
                ss += res.residuals[i] * res.residuals[i];
            }
            std::sort(ang.begin(), ang.end());
            double gap = ang.empty() ? 360 : 360 - (ang.back() - ang.front());
            for (std::size_t i = 1; i < ang.size(); ++i) gap = std::max(gap, ang[i] - ang[i - 1]);
            if (res.normal_ok && gap <= 180.0 && res.state.r > 0) {
                h.fitted = true;
                const Vector3d c = res.state.q + n.dot(b - res.state.q) * n;  // into the plane
                h.center_um = av(c);
                h.radius_um = res.state.r;
                h.n_used = res.n_used;
                h.rms_residual_um = res.n_used > 0 ? std::sqrt(ss / res.n_used) : 0.0;
                h.note = "fitted to the beads in the hole tube";
                return h;
            }
            h.note = "beads in the hole tube do not surround its axis";
        } catch (const InvalidInput& e) {
            h.note = e.what();
        }
    } else {
        h.note = std::to_string(p.size()) + " beads below the bottom plane (4 needed for a fit)";
    }
    h.radius_um = lower_bound_radius(c0);
    h.n_used = int(p.size());
    h.note += p.empty() ? "; no hole seen" : "; radius is the smallest that holds them, centre on the axis";
    return h;
}

ContainerFitResult fit_container(const BeadList& beads, const ContainerFitOptions& opt, const Progress& progress) {
    if (opt.hole_radius_um && !(*opt.hole_radius_um >= 0)) throw InvalidInput("hole radius must be >= 0");
    if (opt.hole_depth_um && !(*opt.hole_depth_um >= 0)) throw InvalidInput("hole depth must be >= 0");
    ContainerFitResult out;
    progress.report(0.0);
    out.cylinder = fit_cylinder(beads, opt.cylinder);
    if (out.cylinder.ill_conditioned) {
        if (!opt.accept_ill_conditioned) {
            throw InvalidInput("cylinder fit is ill-conditioned: " + out.cylinder.warning +
                               " (--accept-ill-conditioned writes it anyway, with the warning)");
        }
        out.warnings.push_back("cylinder: " + out.cylinder.warning);
    }
    progress.report(0.5);
    // Bottom plane, the hole below it, then the plane again without the beads over the hole.
    out.bottom = fit_bottom_plane(beads, out.cylinder.axis_dir, opt.bottom_gap_tolerance_um);
    out.hole = fit_hole(beads, out.cylinder, out.bottom);
    if (out.hole.radius_um > 0) {
        out.bottom = fit_bottom_plane(beads, out.bottom.normal, opt.bottom_gap_tolerance_um, out.hole);
        out.hole = fit_hole(beads, out.cylinder, out.bottom);
    }
    if (!out.hole.fitted && out.hole.n_beads_inside > 0) out.warnings.push_back("hole: " + out.hole.note);
    progress.report(0.9);

    Container& c = out.container;
    c.axis_point_um = out.cylinder.axis_point_um;
    c.axis_dir = out.cylinder.axis_dir;
    c.radius_um = out.cylinder.radius_um;
    c.bottom_point_um = out.bottom.point_um;
    c.bottom_normal = out.bottom.normal;
    c.hole_radius_um = opt.hole_radius_um.value_or(out.hole.radius_um);
    c.hole_depth_um = opt.hole_depth_um.value_or(out.hole.depth_um);
    if (out.hole.fitted) c.hole_center_um = out.hole.center_um;
    c.rms_residual_um = out.cylinder.rms_residual_um;
    c.n_beads_used = out.cylinder.n_used;
    c.source = "beads";
    c.stderr_radius_um = out.cylinder.stderr_radius_um;
    c.stderr_axis_deg = out.cylinder.stderr_axis_deg;
    c.stderr_axis_um = out.cylinder.stderr_axis_um;
    c.axis_bottom_angle_deg = angle_between_deg(c.axis_dir, c.bottom_normal);
    progress.report(1.0);
    return out;
}

}  // namespace tomodem
