// Closed-form cases in LIGGGHTS through the exported deck:
//  - a head-on collision of two beads: LIGGGHTS must reproduce, to round-off,
//    the discrete velocity-Verlet spring-dashpot with the exported k and gamma
//    (so the deck's contact law is the intended one), and that scheme must
//    converge, at first order in dt, to the requested e_n and t_n (it
//    over-damps at the paper's 10 us, where the contact is resolved by 40 steps
//    and a dt = 0.17);
//  - the resting overlap m g / k_n of a bead on the bottom plate and of a
//    two-bead column, which no integrator error touches.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <sstream>

#include "liggghts_run.hpp"
#include "tomodem/liggghts.hpp"

using namespace tomodem;
using namespace tomodem::testing;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kE = 0.001, kT = 4e-4;  // the S4_5 preset (Table II)
constexpr double kR = 250.0, kV = 0.1;   // um, m/s per bead

struct Collision {
    double restitution = 0.0;
    double contact_time_s = 0.0;  // NaN if the beads never separated
};

// Contact start and end by linear interpolation of the gap between recorded
// steps; restitution from the final relative velocity.
struct CollisionTracker {
    double prev_t = 0, prev_gap = 1, t_in = NAN, t_out = NAN;
    void add(double t, double gap) {
        if (std::isnan(t_in) && prev_gap >= 0 && gap < 0) t_in = prev_t + (t - prev_t) * prev_gap / (prev_gap - gap);
        if (!std::isnan(t_in) && std::isnan(t_out) && prev_gap < 0 && gap >= 0) {
            t_out = prev_t + (t - prev_t) * prev_gap / (prev_gap - gap);
        }
        prev_t = t;
        prev_gap = gap;
    }
};

Scene collision_scene(double dt) {
    Scene s;
    s.material = {2500.0, kE, kT, 0.5};
    s.container = paper_container(0.0);
    s.container.radius_um = 20000;
    s.gravity_m_s2 = {0, 0, 0};
    Bead a, b;
    a.id = 1;
    b.id = 2;
    a.radius_um = b.radius_um = kR;
    a.centre_um = {-kR - 25, 0, 5000};  // 50 um gap, closed in 0.25 ms
    b.centre_um = {kR + 25, 0, 5000};
    a.velocity_um_s = {kV * 1e6, 0, 0};
    b.velocity_um_s = {-kV * 1e6, 0, 0};
    s.beads = {a, b};
    s.time_step_s = dt;
    s.snapshot_every_s = dt;  // every step
    s.phases = {{"collide", 0.0012, HoleState::Open}};
    return s;
}

Collision collision_in_liggghts(double dt, const std::string& name) {
    const Scene s = collision_scene(dt);
    const auto dir = fresh_dir(name);
    export_liggghts(s, dir.string());
    const std::string err = run_liggghts(dir, 1);
    EXPECT_EQ(err, "");
    CollisionTracker tr;
    LiggghtsDumpFrame last;
    const auto frame_count = read_liggghts_dump((dir / "post/snapshots.dump").string()).frames_in_file;
    // Read every frame: the dump is small (two atoms).
    std::ifstream in(dir / "post/snapshots.dump");
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::size_t pos = 0;
    for (int f = 0; f < frame_count; ++f) {
        const std::size_t next = text.find("ITEM: TIMESTEP", pos + 1);
        std::istringstream one(text.substr(pos, next == std::string::npos ? std::string::npos : next - pos));
        last = parse_liggghts_dump(one, "snapshots.dump");
        const auto& p = last.beads;
        tr.add(last.timestep * dt, (p[1].centre_um[0] - p[0].centre_um[0] - p[0].radius_um - p[1].radius_um) * 1e-6);
        pos = next;
    }
    std::filesystem::remove_all(dir);
    const double vrel = (last.beads[1].velocity_um_s[0] - last.beads[0].velocity_um_s[0]) * 1e-6;
    return {vrel / (2 * kV), tr.t_out - tr.t_in};
}

// LIGGGHTS' nve/sphere + hooke/stiffness for two beads, head on: half kick,
// drift, force from the half-kicked velocity, half kick.
Collision collision_in_velocity_verlet(double dt, const LiggghtsBinning& b) {
    const double m = 2500.0 * 4.0 / 3.0 * kPi * std::pow(kR * 1e-6, 3), meff = m / 2;
    const double k = b.k_n[0], gamma = b.gamma_n[0] * meff;
    double x1 = (-kR - 25) * 1e-6, x2 = (kR + 25) * 1e-6, v1 = kV, v2 = -kV, f = 0;  // f on bead 2
    CollisionTracker tr;
    const long steps = std::lround(0.0012 / dt);
    for (long s = 1; s <= steps; ++s) {
        v1 -= 0.5 * dt * f / m;
        v2 += 0.5 * dt * f / m;
        x1 += dt * v1;
        x2 += dt * v2;
        const double overlap = 2 * kR * 1e-6 - (x2 - x1);
        f = overlap > 0 ? k * overlap - gamma * (v2 - v1) : 0.0;
        v1 -= 0.5 * dt * f / m;
        v2 += 0.5 * dt * f / m;
        tr.add(s * dt, -overlap);
    }
    return {(v2 - v1) / (2 * kV), tr.t_out - tr.t_in};
}

}  // namespace

TEST(LiggghtsClosedForm, HeadOnCollisionIsTheExportedSpringDashpotUnderVelocityVerlet) {
    const LiggghtsBinning b = bin_radii_for_liggghts(collision_scene(1e-6), {false, false});
    ASSERT_EQ(b.bins.size(), 1u);
    for (const double dt : {1e-5, 1e-6, 1e-7}) {
        const Collision lig = collision_in_liggghts(dt, "collide");
        const Collision ref = collision_in_velocity_verlet(dt, b);
        std::printf("dt %g s: LIGGGHTS e_n %.6g (requested %g), t_n %.6g s (requested %g)\n", dt, lig.restitution, kE,
                    lig.contact_time_s, kT);
        EXPECT_NEAR(lig.restitution / ref.restitution, 1.0, 1e-6) << "dt " << dt;
        if (!std::isnan(ref.contact_time_s)) {
            EXPECT_NEAR(lig.contact_time_s / ref.contact_time_s, 1.0, 1e-6) << "dt " << dt;
        }
    }
}

TEST(LiggghtsClosedForm, CollisionConvergesAtFirstOrderToTheRequestedLaw) {
    const Collision c7 = collision_in_liggghts(1e-7, "conv7");
    const Collision c6 = collision_in_liggghts(1e-6, "conv6");
    const Collision c5 = collision_in_liggghts(1e-5, "conv5");
    const double err7 = c7.restitution / kE - 1, err6 = c6.restitution / kE - 1;
    // At 0.1 us LIGGGHTS is close to the exact oscillator ...
    EXPECT_NEAR(c7.restitution / kE, 1.0, 0.05);
    EXPECT_NEAR(c7.contact_time_s / kT, 1.0, 0.005);
    // ... its error is first order (velocity Verlet evaluates the dashpot at the
    // half-kicked velocity) and always towards more dissipation ...
    EXPECT_LT(err6, 0.0);
    EXPECT_LT(err7, 0.0);
    EXPECT_NEAR(err6 / err7, 10.0, 2.0);
    EXPECT_GT(c6.contact_time_s, kT);
    // ... and at the paper's 10 us the dashpot over-damps: almost no rebound.
    EXPECT_LT(c5.restitution, 0.01 * kE);
}

TEST(LiggghtsClosedForm, RestingOverlapIsWeightOverStiffness) {
    Scene s;
    s.material = {2500.0, kE, kT, 0.5};
    s.container = paper_container(0.0);
    s.time_step_s = 1e-6;
    s.snapshot_every_s = 0;
    const double r = 250, r2 = 300;
    Bead lone, low, high;
    lone.id = 1;
    lone.radius_um = r;
    lone.centre_um = {-1500, 0, r + 1};
    low.id = 2;
    low.radius_um = r2;
    low.centre_um = {1200, 0, r2 + 1};
    high.id = 3;
    high.radius_um = r2;
    high.centre_um = {1200, 0, 3 * r2 + 2};
    s.beads = {lone, low, high};
    s.phases = {{"rest", 0.02, HoleState::Open}};
    const auto dir = fresh_dir("rest");
    const LiggghtsExport x = export_liggghts(s, dir.string());
    ASSERT_TRUE(x.binning.within_tolerance);
    EXPECT_LT(x.binning.max_error_t_n, 1e-12);  // two radii, two exact types
    ASSERT_EQ(run_liggghts(dir, 1), "");
    const LiggghtsDumpFrame f = read_liggghts_dump((dir / "post/final.dump").string());
    ASSERT_EQ(f.beads.size(), 3u);
    // k = m_eff K with K = (pi^2 + ln^2 e)/t^2: overlap on the plate g / K for one
    // bead; a column of two equal beads: 2 g / K at the plate (weight 2m, m_eff m)
    // and 2 g / K between them (weight m, m_eff m/2).
    const double K = (kPi * kPi + std::log(kE) * std::log(kE)) / (kT * kT);
    const double d1 = 9.81 / K * 1e6;  // um
    const double plate = r - f.beads[0].centre_um[2];
    const double low_plate = r2 - f.beads[1].centre_um[2];
    const double between = 2 * r2 - (f.beads[2].centre_um[2] - f.beads[1].centre_um[2]);
    std::printf("resting overlap: %.6g um (m g / k_n = %.6g um); column %.6g and %.6g um (%.6g)\n", plate, d1,
                low_plate, between, 2 * d1);
    EXPECT_NEAR(plate / d1, 1.0, 1e-4);
    EXPECT_NEAR(low_plate / (2 * d1), 1.0, 1e-4);
    EXPECT_NEAR(between / (2 * d1), 1.0, 1e-4);
    std::filesystem::remove_all(dir);
}
