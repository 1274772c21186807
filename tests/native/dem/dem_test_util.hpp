// Small scenes for the DEM tests: a wide container so only the walls a test
// means to use are reachable, and a trajectory recorder that samples every
// step and finds contact instants by cubic Hermite interpolation of the gap.
#pragma once

#include <array>
#include <cmath>
#include <functional>
#include <random>
#include <vector>

#include "tomodem/dem.hpp"

namespace tomodem::test {

// Cylinder of radius 10 cm around the z axis, bottom plane z = 0, no hole.
inline Container wide_container() {
    Container c;
    c.axis_point_um = {0, 0, 0};
    c.axis_dir = {0, 0, 1};
    c.radius_um = 1e5;
    c.bottom_point_um = {0, 0, 0};
    c.bottom_normal = {0, 0, 1};
    return c;
}

inline Bead bead(std::int64_t id, double x, double y, double z, double r) {
    Bead b;
    b.id = id;
    b.centre_um = {x, y, z};
    b.radius_um = r;
    return b;
}

inline Scene base_scene(double e, double tn, double dt, double duration, double mu = 0.0) {
    Scene s;
    s.container = wide_container();
    s.material.restitution = e;
    s.material.contact_time_s = tn;
    s.material.friction = mu;
    s.gravity_m_s2 = {0, 0, 0};
    s.time_step_s = dt;
    s.phases = {{"run", duration, HoleState::Open}};
    s.snapshot_every_s = 0;
    return s;
}

// Every step's state (SI units) of the beads of a scene.
struct Trajectory {
    std::vector<double> t;
    std::vector<BeadList> states;
};

inline Trajectory record(Scene s, SimulationOptions opt = {}) {
    Trajectory tr;
    s.snapshot_every_s = s.time_step_s;
    opt.observer.on_snapshot = [&](const SimulationSnapshot& snap) {
        if (!tr.t.empty() && snap.time_s <= tr.t.back()) return;
        tr.t.push_back(snap.time_s);
        tr.states.push_back(*snap.beads);
    };
    simulate(s, opt, {});
    return tr;
}

// Root of the cubic Hermite interpolant of g over [t0, t1] (g0, g1 of
// opposite signs, derivatives d0, d1), by bisection.
inline double hermite_root(double t0, double t1, double g0, double g1, double d0, double d1) {
    const double h = t1 - t0;
    auto g = [&](double s) {
        const double s2 = s * s, s3 = s2 * s;
        return (2 * s3 - 3 * s2 + 1) * g0 + (s3 - 2 * s2 + s) * h * d0 + (-2 * s3 + 3 * s2) * g1 + (s3 - s2) * h * d1;
    };
    double lo = 0, hi = 1;
    const bool up = g0 < 0;
    for (int i = 0; i < 80; ++i) {
        const double m = 0.5 * (lo + hi);
        ((g(m) < 0) == up ? lo : hi) = m;
    }
    return t0 + 0.5 * (lo + hi) * h;
}

struct ContactMeasure {
    double t_in = NAN, t_out = NAN;
    double v_before = NAN, v_after = NAN;  // normal approach / separation speed
    double duration() const { return t_out - t_in; }
    double restitution() const { return v_after / v_before; }
};

// gap(state) and its time derivative; the contact is the first interval
// with gap <= 0.
inline ContactMeasure measure_contact(const Trajectory& tr, const std::function<double(const BeadList&)>& gap,
                                      const std::function<double(const BeadList&)>& gap_rate) {
    ContactMeasure m;
    for (std::size_t k = 1; k < tr.t.size(); ++k) {
        const double g0 = gap(tr.states[k - 1]), g1 = gap(tr.states[k]);
        if (std::isnan(m.t_in) && g0 > 0 && g1 <= 0) {
            m.t_in = hermite_root(tr.t[k - 1], tr.t[k], g0, g1, gap_rate(tr.states[k - 1]), gap_rate(tr.states[k]));
            m.v_before = -gap_rate(tr.states[k - 1]);
        } else if (!std::isnan(m.t_in) && g0 <= 0 && g1 > 0) {
            m.t_out = hermite_root(tr.t[k - 1], tr.t[k], g0, g1, gap_rate(tr.states[k - 1]), gap_rate(tr.states[k]));
            m.v_after = gap_rate(tr.states[k]);
            break;
        }
    }
    return m;
}

// The paper's receptacle (radius 3 mm, hole tube 1.0 mm long) with `n` beads
// of set 1 (mean radius 275 um, SD 27 um) on a loose jittered lattice above
// the bottom, and the hole tube filled: the state right after pouring, before
// settling. Phases: settle closed, then open.
inline Scene hourglass(int n, double hole_radius_um, double settle_s, double open_s, unsigned seed = 1,
                       double container_radius_um = 3000) {
    Scene s;
    s.container.axis_point_um = {0, 0, 0};
    s.container.axis_dir = {0, 0, 1};
    s.container.radius_um = container_radius_um;
    s.container.bottom_point_um = {0, 0, 1000};
    s.container.bottom_normal = {0, 0, 1};
    s.container.hole_radius_um = hole_radius_um;
    s.container.hole_depth_um = 1000;
    s.phases = {{"settle", settle_s, HoleState::Closed}, {"open", open_s, HoleState::Open}};
    s.snapshot_every_s = 0;
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> radius(275.0, 27.0);
    std::uniform_real_distribution<double> jitter(-20.0, 20.0);
    const double pitch = 2 * 360.0;
    int id = 1;
    // Beads in the hole tube first (they are fixed while the hole is closed).
    for (double z = 1000 - 300; z > 300 && hole_radius_um > 320 && id <= n; z -= pitch) {
        s.beads.push_back(bead(id++, 0, 0, z, std::min(280.0, hole_radius_um - 20)));
    }
    for (int k = 0; id <= n; ++k) {
        for (int j = -5; j <= 5 && id <= n; ++j) {
            for (int i = -5; i <= 5 && id <= n; ++i) {
                const double x = i * pitch + (k % 2) * 0.5 * pitch, y = j * pitch + (k % 2) * 0.5 * pitch;
                if (std::hypot(x, y) > container_radius_um - 380) continue;
                double r = std::clamp(radius(rng), 200.0, 350.0);
                s.beads.push_back(bead(id++, x + jitter(rng), y + jitter(rng), 1000 + 360 + k * 0.9 * pitch, r));
            }
        }
    }
    return s;
}

// Rotation by angle t about the unit axis k (Rodrigues).
inline std::array<double, 3> rotate(const std::array<double, 3>& v, const std::array<double, 3>& k, double t) {
    const double c = std::cos(t), s = std::sin(t), kv = k[0] * v[0] + k[1] * v[1] + k[2] * v[2];
    const std::array<double, 3> kx = {k[1] * v[2] - k[2] * v[1], k[2] * v[0] - k[0] * v[2], k[0] * v[1] - k[1] * v[0]};
    std::array<double, 3> r;
    for (int d = 0; d < 3; ++d) r[d] = v[d] * c + kx[d] * s + k[d] * kv * (1 - c);
    return r;
}

// A scene turned by angle t about the unit axis k through origin (um):
// container, beads, velocities and gravity alike.
inline Scene rotated(Scene s, const std::array<double, 3>& k, double t, const std::array<double, 3>& origin) {
    auto point = [&](const std::array<double, 3>& p) {
        const std::array<double, 3> q = rotate({p[0] - origin[0], p[1] - origin[1], p[2] - origin[2]}, k, t);
        return std::array<double, 3>{q[0] + origin[0], q[1] + origin[1], q[2] + origin[2]};
    };
    s.container.axis_point_um = point(s.container.axis_point_um);
    s.container.axis_dir = rotate(s.container.axis_dir, k, t);
    s.container.bottom_point_um = point(s.container.bottom_point_um);
    s.container.bottom_normal = rotate(s.container.bottom_normal, k, t);
    s.gravity_m_s2 = rotate(s.gravity_m_s2, k, t);
    for (Bead& b : s.beads) {
        b.centre_um = point(b.centre_um);
        b.velocity_um_s = rotate(b.velocity_um_s, k, t);
    }
    return s;
}

}  // namespace tomodem::test
