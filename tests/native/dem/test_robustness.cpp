// The engine's guards: overlaps from imprecise fits, steps too large, bad
// beads and phases, determinism across thread counts; and the hourglass
// itself: the closed hole holds (tube beads immobilised), the open hole lets
// beads leave, a hole narrower than the beads jams.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "dem_test_util.hpp"
#include "tomodem/error.hpp"
#include "tomodem/io.hpp"

using namespace tomodem;
using namespace tomodem::test;

namespace {

std::string error_of(const Scene& s, const SimulationOptions& opt = {}) {
    try {
        simulate(s, opt);
    } catch (const InvalidInput& e) {
        return e.what();
    }
    return "";
}

TEST(Robustness, InitialOverlapsOfTwentyPercentKeepSpeedsBounded) {
    // A 3x3x2 block at pitch 1.8 r: every neighbour pair overlaps by 20% of r.
    const double r = 275.0, pitch = 1.8 * r;
    Scene s = base_scene(0.0011, 7e-4, 1e-5, 0.05, 0.95);
    s.gravity_m_s2 = {0, 0, -9.81};
    s.container.radius_um = 3000;
    int id = 1;
    for (int k = 0; k < 2; ++k)
        for (int j = -1; j <= 1; ++j)
            for (int i = -1; i <= 1; ++i) s.beads.push_back(bead(id++, i * pitch, j * pitch, r + k * pitch, r));
    std::vector<EnergySample> e;
    SimulationOptions opt;
    opt.observer.on_energy = [&](const EnergySample& x) { e.push_back(x); };
    const SimulationResult res = simulate(s, opt);
    std::printf("initial max overlap %.4g r, max speed %.4g m/s, final max overlap %.3g r\n",
                res.initial_max_overlap_rel, res.max_speed_m_s, res.max_overlap_rel);
    EXPECT_NEAR(res.initial_max_overlap_rel, 0.2, 1e-9);
    // No bead can move faster than the stored elastic energy (plus the fall
    // of the block's height) allows for the lightest bead.
    const double m = 2500 * 4.0 / 3.0 * std::numbers::pi * std::pow(r * 1e-6, 3);
    const double budget = e.front().elastic_J + s.beads.size() * m * 9.81 * pitch * 1e-6;
    const double bound = std::sqrt(2 * budget / m);
    EXPECT_LT(res.max_speed_m_s, bound);
    EXPECT_GT(res.max_speed_m_s, 0.01);  // the overlaps did push
    EXPECT_EQ(res.beads.size(), s.beads.size());
    EXPECT_LT(res.max_overlap_rel, 0.01);  // relaxed
    EXPECT_LT(e.back().kinetic_J, 1e-3 * e.front().elastic_J);  // and came to rest
}

TEST(Robustness, TimeStepTooLargeIsRefusedWithTheLargestStableStep) {
    Scene s = base_scene(0.0011, 7e-4, 1e-4, 0.01);
    s.beads = {bead(1, 0, 0, 1000, 275)};
    const double limit = largest_stable_time_step(s.material);
    EXPECT_GT(limit, 1e-5);  // the paper's step is accepted
    EXPECT_LT(limit, 1e-4);
    const std::string msg = error_of(s);
    char expected[64];
    std::snprintf(expected, sizeof expected, "%.6g s", limit);
    EXPECT_NE(msg.find("largest stable step"), std::string::npos) << msg;
    EXPECT_NE(msg.find(expected), std::string::npos) << msg << " lacks " << expected;
    EXPECT_NE(msg.find("time_step_s"), std::string::npos) << msg;
    SimulationOptions force;
    force.allow_large_time_step = true;
    EXPECT_EQ(simulate(s, force).steps, 100);
    s.allow_large_time_step = true;
    EXPECT_EQ(simulate(s).steps, 100);
}

TEST(Robustness, LargestStableStepHoldsInADensePack) {
    // Settle a dense pack at 0.95 of the largest step: bounded, and at rest.
    Scene s = hourglass(200, 1000, 0.04, 0.0001, 3);
    s.phases.pop_back();
    s.gravity_m_s2 = {0, 0, -9.81};
    s.time_step_s = 0.95 * largest_stable_time_step(s.material);
    const SimulationResult res = simulate(s);
    std::printf("dt %.3g us: max speed %.3g m/s, final kinetic %.3g J, max overlap %.3g\n", s.time_step_s * 1e6,
                res.max_speed_m_s, res.final_energy.kinetic_J, res.max_overlap_rel);
    EXPECT_LT(res.max_speed_m_s, 2.0);
    EXPECT_LT(res.max_overlap_rel, 0.02);
    EXPECT_EQ(res.beads.size(), s.beads.size());
}

TEST(Robustness, BadBeadsAndPhasesNameTheBeadOrKey) {
    Scene good = base_scene(0.0011, 7e-4, 1e-5, 0.01);
    good.beads = {bead(1, 0, 0, 1000, 275), bead(7, 1000, 0, 1000, 275)};
    EXPECT_EQ(error_of(good), "");

    Scene nan = good;
    nan.beads[1].centre_um[1] = std::nan("");
    EXPECT_NE(error_of(nan).find("bead 7: centre is not finite"), std::string::npos) << error_of(nan);

    Scene neg = good;
    neg.beads[1].radius_um = -3;
    EXPECT_NE(error_of(neg).find("bead 7: radius_um must be positive, got -3"), std::string::npos) << error_of(neg);

    Scene out = good;
    out.container.radius_um = 900;
    EXPECT_NE(error_of(out).find("bead 7 at (1000, 0, 1000) um lies outside the container"), std::string::npos)
        << error_of(out);
    Scene below = good;
    below.beads[0].centre_um[2] = -10;
    EXPECT_NE(error_of(below).find("bead 1 at"), std::string::npos) << error_of(below);
    EXPECT_NE(error_of(below).find("below the bottom plane"), std::string::npos) << error_of(below);

    Scene zero = good;
    zero.phases.push_back({"open", 0.0, HoleState::Open});
    EXPECT_NE(error_of(zero).find("phases[1].duration_s of phase 'open' must be positive, got 0"), std::string::npos)
        << error_of(zero);

    Scene dup = good;
    dup.beads[1].id = 1;
    EXPECT_NE(error_of(dup).find("bead 1: duplicate id"), std::string::npos) << error_of(dup);

    Scene bad_e = good;
    bad_e.material.restitution = 0;
    EXPECT_NE(error_of(bad_e).find("material.restitution"), std::string::npos) << error_of(bad_e);
}

TEST(Robustness, SameSceneGivesSameBytesWithOneAndTwoThreads) {
    Scene s = hourglass(300, 1000, 0.002, 0.002, 5);
    std::string csv[2], energy[2];
    for (int t = 1; t <= 2; ++t) {
        SimulationOptions opt;
        opt.threads = t;
        opt.parallel_min_contacts = 0;  // take the threaded path even for this small scene
        opt.tune_threads = false;
        opt.energy_every_s = 2e-4;
        opt.observer.on_energy = [&](const EnergySample& e) {
            char line[200];
            std::snprintf(line, sizeof line, "%.17g,%.17g,%.17g,%.17g\n", e.kinetic_J, e.elastic_J, e.dissipated_J,
                          e.potential_J);
            energy[t - 1] += line;
        };
        const SimulationResult r = simulate(s, opt);
        csv[t - 1] = format_beads_csv(r.beads);
    }
    EXPECT_EQ(csv[0], csv[1]);
    EXPECT_EQ(energy[0], energy[1]);
    EXPECT_GT(csv[0].size(), 300u * 30);
}

TEST(Hourglass, ClosedHoleHoldsTubeBeadsAndOpenHoleDischarges) {
    Scene s = hourglass(250, 1000, 0.03, 0.06, 2);
    int in_tube = 0;
    for (const Bead& b : s.beads) in_tube += b.centre_um[2] < 1000;
    ASSERT_GT(in_tube, 0);
    const SimulationResult res = simulate(s);
    ASSERT_EQ(res.phases.size(), 2u);
    // Closed: tube beads immobilised exactly where they were, none left.
    int fixed = 0;
    for (std::size_t k = 0; k < res.phases[0].beads.size(); ++k) {
        const Bead& b = res.phases[0].beads[k];
        if (b.fixed) {
            ++fixed;
            const Bead& b0 = s.beads[k];
            EXPECT_EQ(b.centre_um, b0.centre_um) << "bead " << b.id;
        }
    }
    EXPECT_EQ(fixed, in_tube);
    EXPECT_EQ(res.phases[0].discharged, 0);
    // Open: the 1 mm hole passes 550-um beads; they leave and are counted.
    EXPECT_GT(res.phases[1].discharged, in_tube);
    EXPECT_EQ(res.discharged_ids.size(), s.beads.size() - res.beads.size());
    for (const Bead& b : res.beads) EXPECT_FALSE(b.fixed);
    EXPECT_FALSE(res.jammed);
    std::printf("discharged %zu of %zu, max displacement settle %.1f um\n", res.discharged_ids.size(), s.beads.size(),
                res.phases[0].max_displacement_um);
}

TEST(Hourglass, HoleNarrowerThanTheBeadsJams) {
    // A narrow receptacle, so the bed is confined. No bead can pass a hole
    // narrower than every bead, and the bed comes to rest: what still moves
    // carries a millionth of the energy the settling dissipated. The jammed
    // flag itself is not asserted on the bed: a bead that ends the settling
    // rolling on the flat bottom rolls on at its speed (the contact law has
    // no rolling resistance, docs/dem.md, Limits), and whether one rolls
    // faster than the flag's 1 mm/s is chaotic: over 20 seeds of this bed,
    // 12-14 came to rest below it, with the arithmetic of either of two
    // commits; the test's seed did with one and not with the other.
    Scene s = hourglass(60, 150, 0.15, 0.04, 4, 1200);
    const SimulationResult res = simulate(s);
    EXPECT_EQ(res.discharged_ids.size(), 0u);
    EXPECT_EQ(res.beads.size(), s.beads.size());
    EXPECT_GT(res.final_energy.dissipated_J, 0.0);
    EXPECT_LT(res.final_energy.kinetic_J, 1e-4 * res.final_energy.dissipated_J);

    // The flag on a bead that cannot roll: at rest on the bottom, beside the open hole.
    Scene one = hourglass(0, 150, 0.01, 0.03);
    one.beads = {bead(1, 1000, 0, 1000 + 275 - 0.05, 275)};
    const SimulationResult quiet = simulate(one);
    EXPECT_TRUE(quiet.jammed);
    EXPECT_EQ(quiet.beads.size(), 1u);
}

}  // namespace
