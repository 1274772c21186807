// Closed-form checks of the contact law beyond single normal impacts: the
// static overlap m g / k_n, a sliding sphere that ends rolling at 5/7 of its
// speed, an oblique impact in gross sliding, energy conservation with e = 1.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

#include "dem_test_util.hpp"

using namespace tomodem;
using namespace tomodem::test;

namespace {

double bead_mass(double r_um, double density) { return density * 4.0 / 3.0 * std::numbers::pi * std::pow(r_um * 1e-6, 3); }

TEST(ClosedForm, RestingSphereSinksByMgOverKn) {
    const double r = 275.0, g = 9.81;
    Scene s = base_scene(0.0011, 7e-4, 1e-5, 0.03);
    s.gravity_m_s2 = {0, 0, -g};
    s.beads = {bead(1, 100, -50, r, r)};
    const SimulationResult res = simulate(s);
    const double m = bead_mass(r, s.material.density_kg_m3);
    const double kn = contact_coefficients(s.material, m).k_n;  // wall: effective mass = bead mass
    const double expected_um = m * g / kn * 1e6;
    const double overlap_um = r - res.beads[0].centre_um[2];
    std::printf("static overlap %.6g um, m g / k_n = %.6g um\n", overlap_um, expected_um);
    EXPECT_NEAR(overlap_um, expected_um, 0.005 * expected_um);
    EXPECT_LT(std::abs(res.beads[0].velocity_um_s[2]), 1e-6);
}

TEST(ClosedForm, SlidingSphereEndsRollingAtFiveSevenths) {
    const double r = 275.0, g = 9.81, v0 = 0.1e6;
    Scene s = base_scene(0.0011, 7e-4, 1e-5, 0.04, 0.3);
    s.gravity_m_s2 = {0, 0, -g};
    const double m = bead_mass(r, s.material.density_kg_m3);
    Bead b = bead(1, 0, 0, r - m * g / contact_coefficients(s.material, m).k_n * 1e6, r);
    b.velocity_um_s = {v0, 0, 0};
    s.beads = {b};
    const SimulationResult res = simulate(s);
    const Bead& f = res.beads[0];
    std::printf("final speed %.6g of v0 (5/7 = %.6g), spin*r/v = %.6g\n", f.velocity_um_s[0] / v0, 5.0 / 7.0,
                f.angular_velocity_rad_s[1] * r / f.velocity_um_s[0]);
    EXPECT_NEAR(f.velocity_um_s[0] / v0, 5.0 / 7.0, 0.005 * 5.0 / 7.0);
    EXPECT_NEAR(f.angular_velocity_rad_s[1] * r / f.velocity_um_s[0], 1.0, 0.005);  // rolling without slip
    // Sliding lasts 2 v0 / (7 mu g); the distance covered then is closed form too.
    const double ts = 2 * 0.1 / (7 * 0.3 * g), vf = 5.0 / 7.0 * 0.1;
    const double x_expected = (0.1 * ts - 0.5 * 0.3 * g * ts * ts + vf * (0.04 - ts)) * 1e6;
    EXPECT_NEAR(f.centre_um[0], x_expected, 0.005 * x_expected);
}

TEST(ClosedForm, ObliqueImpactInGrossSliding) {
    // Coulomb friction acts over the whole contact: the tangential velocity
    // drops by mu (1 + e) v_n and the spin gains 5/2 mu (1 + e) v_n / r.
    // e = 0.9: the unclipped dashpot's attractive end of the contact, where no
    // friction acts, carries under 0.1% of the normal impulse.
    const double r = 275.0, vn = 0.1e6, vt = 0.5e6, mu = 0.1, e = 0.9;
    Scene s = base_scene(e, 7e-4, 1e-5, 3e-3, mu);
    Bead b = bead(1, 0, 0, r + 0.1e6 * 2.43e-5, r);
    b.velocity_um_s = {vt, 0, -vn};
    s.beads = {b};
    const SimulationResult res = simulate(s);
    const Bead& f = res.beads[0];
    const double dvt = vt - f.velocity_um_s[0], dvt_expected = mu * (1 + e) * vn;
    std::printf("tangential restitution %.6g (closed form %.6g), spin %.6g rad/s (closed form %.6g)\n",
                f.velocity_um_s[0] / vt, 1 - mu * (1 + e) * vn / vt, f.angular_velocity_rad_s[1],
                2.5 * dvt_expected / r);
    EXPECT_NEAR(f.velocity_um_s[2] / vn, e, 0.005 * e);
    EXPECT_NEAR(dvt, dvt_expected, 0.005 * dvt_expected);
    EXPECT_NEAR(f.velocity_um_s[0] / vt, 1 - mu * (1 + e) * vn / vt, 0.005);
    EXPECT_NEAR(f.angular_velocity_rad_s[1], 2.5 * dvt_expected / r, 0.005 * 2.5 * dvt_expected / r);
}

// Beads on a grid in a closed cylinder, random velocities, gravity.
Scene bouncing_box(int nx, int nz, double e, double mu, double dt, double duration, unsigned seed) {
    Scene s = base_scene(e, 7e-4, dt, duration, mu);
    s.gravity_m_s2 = {0, 0, -9.81};
    s.container.radius_um = 1500;
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(-1, 1);
    int id = 1;
    for (int k = 0; k < nz; ++k)
        for (int j = 0; j < nx; ++j)
            for (int i = 0; i < nx; ++i) {
                const double x = (i - 0.5 * (nx - 1)) * 700, y = (j - 0.5 * (nx - 1)) * 700;
                if (x * x + y * y > 1100.0 * 1100.0) continue;
                Bead b = bead(id++, x, y, 400 + k * 700, 250 + 40 * u(rng));
                b.velocity_um_s = {1e5 * u(rng), 1e5 * u(rng), 1e5 * u(rng)};
                s.beads.push_back(b);
            }
    return s;
}

class EnergyTest : public ::testing::TestWithParam<std::pair<double, double>> {};

// e = 1, no friction, 1e5 steps: the total energy stays put. The tolerance
// is per step size (measured 4e-8 at 1 us, 4e-5 at 10 us: what remains is the
// splitting between simultaneous contacts of one bead, second order in dt).
TEST_P(EnergyTest, ElasticFrictionlessRunConservesEnergyOver1e5Steps) {
    const auto [dt, tolerance] = GetParam();
    Scene s = bouncing_box(4, 3, 1.0, 0.0, dt, 1e5 * dt, 7);
    std::vector<EnergySample> samples;
    SimulationOptions opt;
    opt.observer.on_energy = [&](const EnergySample& e) { samples.push_back(e); };
    const SimulationResult res = simulate(s, opt);
    ASSERT_EQ(res.steps, 100000);
    const double e0 = samples.front().kinetic_J + samples.front().elastic_J + samples.front().potential_J;
    // Potential energy is measured from z = 0; scale the error by the part that
    // moves: the kinetic energy at the start plus the potential above the floor.
    double scale = samples.front().kinetic_J;
    for (const Bead& b : s.beads) scale += bead_mass(b.radius_um, 2500) * 9.81 * (b.centre_um[2] - b.radius_um) * 1e-6;
    double worst = 0.0;
    for (const auto& e : samples) worst = std::max(worst, std::abs(e.kinetic_J + e.elastic_J + e.potential_J - e0));
    std::printf("%zu beads, %zu samples: worst energy error %.3g of the mechanical energy\n", s.beads.size(),
                samples.size(), worst / scale);
    EXPECT_LT(worst / scale, tolerance);
    EXPECT_GT(samples.back().kinetic_J, 0.5 * samples.front().kinetic_J);  // still bouncing, nothing damped
}

INSTANTIATE_TEST_SUITE_P(Steps, EnergyTest, ::testing::Values(std::pair{1e-6, 1e-6}, std::pair{1e-5, 2e-4}));

}  // namespace
