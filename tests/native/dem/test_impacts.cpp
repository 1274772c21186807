// Restitution and duration of single impacts against the damped oscillator's
// closed form: e and t_n exactly as asked, at dt = 0.1, 1 and 10 us, for the
// paper's hard parameters (e_n = 0.0011, t_n = 0.7 ms: damping time 0.1 ms,
// ten 10-us steps) and an elastic-ish one. Tolerance 0.5% (issue 6).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "dem_test_util.hpp"

using namespace tomodem;
using namespace tomodem::test;

namespace {

struct Case {
    double e, tn, dt;
};

ContactMeasure sphere_wall(const Case& c) {
    // A bead above the bottom plane falling at 0.2 m/s; the gap is not a whole
    // number of steps, so the contact starts inside a step.
    const double r = 275.0, v = 0.2e6;  // um, um/s
    Scene s = base_scene(c.e, c.tn, c.dt, 3.2 * c.tn + 5.37 * c.dt);
    Bead b = bead(1, 0, 0, r + v * 3.37 * c.dt, r);
    b.velocity_um_s = {0, 0, -v};
    s.beads = {b};
    const Trajectory tr = record(s);
    return measure_contact(
        tr, [](const BeadList& bl) { return bl[0].centre_um[2] - bl[0].radius_um; },
        [](const BeadList& bl) { return bl[0].velocity_um_s[2]; });
}

ContactMeasure sphere_sphere(const Case& c) {
    // Unequal beads (masses 1 : 2.2) approaching head-on at 0.3 m/s relative.
    const double r1 = 250.0, r2 = 325.0, v1 = 0.2e6, v2 = -0.1e6;
    Scene s = base_scene(c.e, c.tn, c.dt, 3.2 * c.tn + 7.71 * c.dt);
    const double gap0 = (v1 - v2) * 2.71 * c.dt;
    Bead a = bead(1, -r1 - 0.5 * gap0, 0, 2000, r1), b = bead(2, r2 + 0.5 * gap0, 0, 2000, r2);
    a.velocity_um_s = {v1, 0, 0};
    b.velocity_um_s = {v2, 0, 0};
    s.beads = {a, b};
    const Trajectory tr = record(s);
    return measure_contact(
        tr,
        [](const BeadList& bl) {
            return bl[1].centre_um[0] - bl[0].centre_um[0] - bl[0].radius_um - bl[1].radius_um;
        },
        [](const BeadList& bl) { return bl[1].velocity_um_s[0] - bl[0].velocity_um_s[0]; });
}

class ImpactTest : public ::testing::TestWithParam<Case> {};

TEST_P(ImpactTest, SphereWallHasRequestedRestitutionAndDuration) {
    const Case c = GetParam();
    const ContactMeasure m = sphere_wall(c);
    std::printf("sphere-wall  e=%.4g tn=%.4g dt=%.3g: measured e=%.7g (%+.1e) t_n=%.7g s (%+.1e)\n", c.e, c.tn, c.dt,
                m.restitution(), m.restitution() / c.e - 1, m.duration(), m.duration() / c.tn - 1);
    ASSERT_FALSE(std::isnan(m.t_out)) << "no separation";
    EXPECT_NEAR(m.restitution(), c.e, 0.005 * c.e);
    EXPECT_NEAR(m.duration(), c.tn, 0.005 * c.tn);
}

TEST_P(ImpactTest, SphereSphereHasRequestedRestitutionAndDuration) {
    const Case c = GetParam();
    const ContactMeasure m = sphere_sphere(c);
    std::printf("sphere-sphere e=%.4g tn=%.4g dt=%.3g: measured e=%.7g (%+.1e) t_n=%.7g s (%+.1e)\n", c.e, c.tn, c.dt,
                m.restitution(), m.restitution() / c.e - 1, m.duration(), m.duration() / c.tn - 1);
    ASSERT_FALSE(std::isnan(m.t_out)) << "no separation";
    EXPECT_NEAR(m.restitution(), c.e, 0.005 * c.e);
    EXPECT_NEAR(m.duration(), c.tn, 0.005 * c.tn);
}

INSTANTIATE_TEST_SUITE_P(PaperAndElastic, ImpactTest,
                         ::testing::Values(Case{0.0011, 7e-4, 1e-5}, Case{0.0011, 7e-4, 1e-6}, Case{0.0011, 7e-4, 1e-7},
                                           Case{0.001, 4e-4, 1e-5}, Case{0.001, 4e-4, 1e-6},
                                           Case{0.9, 7e-4, 1e-5}, Case{0.9, 7e-4, 1e-6}, Case{0.9, 7e-4, 1e-7}));

// Momentum is exchanged by equal and opposite impulses: the unequal pair's
// total momentum is the same before and after the impact.
TEST(Impact, SphereSphereConservesMomentum) {
    const double r1 = 250.0, r2 = 325.0;
    Scene s = base_scene(0.3, 7e-4, 1e-5, 2e-3);
    Bead a = bead(1, -300, 0, 2000, r1), b = bead(2, 300, 0, 2000, r2);
    a.velocity_um_s = {2e5, 1e4, 0};
    b.velocity_um_s = {-1e5, 0, 3e3};
    s.beads = {a, b};
    const SimulationResult res = simulate(s);
    const double m1 = r1 * r1 * r1, m2 = r2 * r2 * r2;
    for (int d = 0; d < 3; ++d) {
        const double before = m1 * a.velocity_um_s[d] + m2 * b.velocity_um_s[d];
        const double after = m1 * res.beads[0].velocity_um_s[d] + m2 * res.beads[1].velocity_um_s[d];
        EXPECT_NEAR(after, before, 1e-9 * m2 * 2e5) << "axis " << d;
    }
    EXPECT_LT(res.beads[0].velocity_um_s[0], 0.0);  // it bounced
}

// The hard case is real: plain velocity Verlet with the same spring-dashpot
// (what LIGGGHTS 3.8 and LAMMPS integrate) gives, at the paper's 10-us step,
// a contact of 0.96 ms and e ~ 3e-5 instead of 0.7 ms and 0.0011.
TEST(Impact, PlainVelocityVerletOverDampsAtThePapersStep) {
    const double e = 0.0011, tn = 7e-4, dt = 1e-5;
    const double a = -std::log(e) / tn, wd = std::numbers::pi / tn, w0sq = wd * wd + a * a;
    double x = 3.37 * dt * 0.2, v = -0.2, t = 0, t_in = -1, t_out = -1, v_in = 0, v_out = 0;
    auto force = [&](double x, double v) { return x < 0 ? -w0sq * x - 2 * a * v : 0.0; };
    double f = force(x, v);
    for (int k = 0; k < 100000 && t_out < 0; ++k) {
        const double xo = x, vo = v;
        v += 0.5 * dt * f, x += dt * v, f = force(x, v), v += 0.5 * dt * f, t += dt;
        if (t_in < 0 && xo > 0 && x <= 0) t_in = t - dt + dt * xo / (xo - x), v_in = -vo;
        if (t_in >= 0 && xo <= 0 && x > 0) t_out = t - dt + dt * -xo / (x - xo), v_out = v;
    }
    std::printf("velocity Verlet at dt = 10 us: e = %.3g, t_n = %.4g ms\n", v_out / v_in, (t_out - t_in) * 1e3);
    EXPECT_NEAR(t_out - t_in, 0.96e-3, 0.01e-3);
    EXPECT_LT(v_out / v_in, 0.1 * e);
    const ContactMeasure ours = sphere_wall({e, tn, dt});
    EXPECT_NEAR(ours.restitution(), e, 0.005 * e);
}

}  // namespace
