// The engine's fast paths must not change the physics (docs/dem.md,
// "Performance"): the one-thread path scatters each contact's impulses as it
// goes, the threaded path stores them and gathers per bead, and both must sum
// the same terms in the same order; the neighbour-list skin only decides how
// often the list is rebuilt, never which contacts act.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "dem/pair_kernel.hpp"
#include "dem/share_balance.hpp"
#include "dem/thread_tuner.hpp"
#include "dem_test_util.hpp"

namespace tomodem {
namespace {

using test::hourglass;

// Bitwise equality of two final states (positions, velocities, spins, flags).
void expect_same_bits(const SimulationResult& a, const SimulationResult& b) {
    ASSERT_EQ(a.beads.size(), b.beads.size());
    for (std::size_t k = 0; k < a.beads.size(); ++k) {
        const Bead &p = a.beads[k], &q = b.beads[k];
        ASSERT_EQ(p.id, q.id);
        EXPECT_EQ(std::memcmp(p.centre_um.data(), q.centre_um.data(), sizeof(double) * 3), 0) << "bead " << p.id;
        EXPECT_EQ(std::memcmp(p.velocity_um_s.data(), q.velocity_um_s.data(), sizeof(double) * 3), 0) << "bead " << p.id;
        EXPECT_EQ(std::memcmp(p.angular_velocity_rad_s.data(), q.angular_velocity_rad_s.data(), sizeof(double) * 3), 0)
            << "bead " << p.id;
        EXPECT_EQ(p.fixed, q.fixed) << "bead " << p.id;
    }
    EXPECT_EQ(a.discharged_ids, b.discharged_ids);
    EXPECT_EQ(a.particle_steps, b.particle_steps);
    // Run-wide maxima are reductions over beads and contacts: equal too (a
    // maximum written to the shared variable inside the threaded reduction
    // loop once made max_speed_m_s differ between thread counts).
    EXPECT_EQ(a.max_speed_m_s, b.max_speed_m_s);
    EXPECT_EQ(a.run_max_overlap_rel, b.run_max_overlap_rel);
    EXPECT_EQ(a.final_energy.kinetic_J, b.final_energy.kinetic_J);
}

// A dense pack that discharges: contacts of free beads with free and with
// immobilised beads, every wall, beads leaving, many list rebuilds.
Scene discharging_pack() {
    Scene s = hourglass(160, 1000, 0.01, 0.015, 11);
    s.material.friction = 0.95;
    return s;
}

// With 3 threads a bead's contacts can span three shares of the pair list.
TEST(FastPaths, ScatterAndGatherGiveTheSameBitsOnADischargingPack) {
    const Scene s = discharging_pack();
    SimulationOptions one;
    one.threads = 1;
    const SimulationResult a = simulate(s, one, {});
    ASSERT_GT(a.discharged_ids.size(), 0u);  // the case of interest: beads leave
    for (const int threads : {2, 3}) {
        SimulationOptions team;
        team.threads = threads;
        team.parallel_min_contacts = 0;  // force the threaded path
        team.tune_threads = false;
        SCOPED_TRACE("threads " + std::to_string(threads));
        expect_same_bits(a, simulate(s, team, {}));
    }
}

// The AVX2 pair kernel transcribes the scalar contact code operation by
// operation (dem/pair_kernel.cpp): same bits on both the scattered and the
// gathered path, with friction (sliding and sticking contacts, springs
// rotated) and without it.
TEST(FastPaths, VectorPairKernelGivesTheScalarBits) {
    if (!dem::pair_kernel_available()) GTEST_SKIP() << "this CPU has no AVX2";
    for (const double mu : {0.95, 0.0}) {
        Scene s = discharging_pack();
        s.material.friction = mu;
        for (const int threads : {1, 2}) {
            SimulationOptions vec, sca;
            vec.threads = sca.threads = threads;
            vec.parallel_min_contacts = sca.parallel_min_contacts = 0;
            vec.tune_threads = sca.tune_threads = false;
            sca.vector_kernel = false;
            const SimulationResult a = simulate(s, vec, {}), b = simulate(s, sca, {});
            ASSERT_GT(a.discharged_ids.size(), 0u);
            SCOPED_TRACE("friction " + std::to_string(mu) + ", threads " + std::to_string(threads));
            expect_same_bits(a, b);
        }
    }
}

// The wall kernel (dem/wall_kernel.cpp) in a container tilted by 20
// degrees: no wall normal or axis along a coordinate, so every lane of the
// cylinder, plane and shutter geometry carries all three components.
TEST(FastPaths, VectorKernelsGiveTheScalarBitsInATiltedContainer) {
    if (!dem::pair_kernel_available()) GTEST_SKIP() << "this CPU has no AVX2";
    const Scene s = test::rotated(discharging_pack(), {0.6, 0.8, 0.0}, 20.0 * std::acos(-1.0) / 180.0, {100, -200, 1000});
    SimulationOptions vec, sca;
    vec.threads = sca.threads = 1;
    sca.vector_kernel = false;
    const SimulationResult a = simulate(s, vec, {}), b = simulate(s, sca, {});
    ASSERT_GT(a.discharged_ids.size(), 0u);
    expect_same_bits(a, b);
}

TEST(FastPaths, NeighbourSkinChangesRebuildsButNotTheTrajectory) {
    const Scene s = discharging_pack();
    SimulationOptions thin, thick;
    thin.threads = thick.threads = 1;
    thin.skin_rel = 0.05;   // rebuilt often
    thick.skin_rel = 0.6;   // many more listed pairs that do not touch
    expect_same_bits(simulate(s, thin, {}), simulate(s, thick, {}));
}

// One fast bead through a still lattice: the list is rebuilt from the two
// largest displacements (the projectile's and a struck bead's), not at half
// the skin of the projectile alone, and a thin skin must still catch every
// contact, including those that begin inside a step.
TEST(FastPaths, OneFastBeadThroughAStillLatticeMissesNoContactWithAThinSkin) {
    Scene s = test::base_scene(0.5, 4e-4, 1e-5, 0.012, 0.3);
    std::int64_t id = 1;
    for (int a = 0; a < 4; ++a) {
        for (int b = 0; b < 4; ++b) {
            s.beads.push_back(test::bead(id++, 1000.0 * a, 1000.0 * b + 37.0 * a, 5000.0, 250.0));
        }
    }
    // Head-on at the lattice's first bead, 1 m/s: 10 um a step. The thin
    // skin, 25 um, is just above what a pair can close in one step (2 v dt =
    // 20 um, docs/dem.md "Limits"). The gap, 327 um, is 27 um after 30 steps:
    // a test blind to the step's own closing would rebuild every 3 steps
    // (30 um moved > 25), leave the pair out at that gap and miss its first
    // contact step.
    Bead shot = test::bead(id, -827.0, 0.0, 5000.0, 250.0);
    shot.velocity_um_s = {1.0e6, 0.0, 0.0};
    s.beads.push_back(shot);
    SimulationOptions thin, thick;
    thin.threads = thick.threads = 1;
    thin.skin_rel = 0.1;
    thick.skin_rel = 0.6;
    const SimulationResult a = simulate(s, thin, {}), b = simulate(s, thick, {});
    // The shot struck the lattice: at least one lattice bead moves.
    double moved = 0.0;
    for (const Bead& q : a.beads) {
        if (q.id != id) moved = std::max(moved, std::abs(q.velocity_um_s[0]));
    }
    EXPECT_GT(moved, 1e4);  // um/s
    expect_same_bits(a, b);
}

}  // namespace
}  // namespace tomodem

namespace tomodem {
namespace {

// The tuner (dem/thread_tuner.hpp) keeps whichever path its probes timed
// faster, and probes less often while the verdict holds.
std::vector<bool> tuned_path(dem::ThreadTuner& t, std::int64_t steps, double serial_s, double team_s) {
    std::vector<bool> on_team;
    for (std::int64_t s = 0; s < steps; ++s) {
        const bool team = t.threaded(s);
        on_team.push_back(team);
        if (t.probing()) t.record(team ? team_s : serial_s);
    }
    return on_team;
}

TEST(ThreadTuner, KeepsTheFasterPathAndProbesLessOftenWhileItHolds) {
    dem::ThreadTuner slow_team(true);
    const auto a = tuned_path(slow_team, 20000, 1e-4, 1e-3);
    EXPECT_FALSE(slow_team.team());
    const auto team_steps = std::count(a.begin(), a.end(), true);
    EXPECT_GT(team_steps, 0);
    EXPECT_LT(team_steps, 200);  // probes only: 16 steps each, periods 1000, 2000, 4000, ...
    dem::ThreadTuner fast_team(true);
    const auto b = tuned_path(fast_team, 20000, 1e-3, 1e-4);
    EXPECT_TRUE(fast_team.team());
    EXPECT_GT(std::count(b.begin(), b.end(), true), 19800);
    dem::ThreadTuner off(false);
    const auto c = tuned_path(off, 1000, 1e-3, 1e-4);
    EXPECT_EQ(std::count(c.begin(), c.end(), true), 0);
}

TEST(ThreadTuner, TunedRunGivesTheBitsOfTheTeamRun) {
    const Scene s = discharging_pack();
    SimulationOptions tuned, team;
    tuned.threads = team.threads = 2;
    tuned.parallel_min_contacts = team.parallel_min_contacts = 0;
    team.tune_threads = false;
    const SimulationResult a = simulate(s, tuned, {}), b = simulate(s, team, {});
    expect_same_bits(a, b);
    EXPECT_EQ(b.team_steps, b.steps);
    EXPECT_GT(a.team_steps, 0);
}

// The balancer (dem/share_balance.hpp) moves work from the thread that takes
// longer per unit of work to the other, by half the step that would equalise
// them; it keeps the split while the threads take equally long, and one
// sample stretched by a lost core does not move it.
TEST(ShareBalancer, MovesWorkTowardsEqualTimesAndIgnoresOneOutlier) {
    dem::ShareBalancer b;
    EXPECT_EQ(b.fractions(2), (std::vector<double>{0.5, 0.5}));
    b.rebalance();  // no samples yet: unchanged
    EXPECT_EQ(b.fractions(2), (std::vector<double>{0.5, 0.5}));
    for (int s = 0; s < 64; ++s) b.record(0, 30e-6), b.record(1, 30e-6);
    b.record(1, 4e-3);  // one step that lost its core for a scheduler tick
    b.rebalance();
    EXPECT_NEAR(b.fractions(2)[0], 0.5, 1e-12);
    // Thread 1 twice as slow per unit: equal times want 2/3 of the work on
    // thread 0; half-way there is 7/12.
    for (int s = 0; s < 32; ++s) b.record(0, 20e-6), b.record(1, 40e-6);
    b.rebalance();
    EXPECT_NEAR(b.fractions(2)[0], 7.0 / 12.0, 1e-12);
    EXPECT_NEAR(b.fractions(2)[0] + b.fractions(2)[1], 1.0, 1e-12);
    // Too few steps since the last split: kept.
    for (int s = 0; s < 5; ++s) b.record(0, 10e-6), b.record(1, 90e-6);
    b.rebalance();
    EXPECT_NEAR(b.fractions(2)[0], 7.0 / 12.0, 1e-12);
    // However lopsided the times, no share is emptied.
    for (int k = 0; k < 20; ++k) {
        for (int s = 0; s < 32; ++s) b.record(0, 1e-6), b.record(1, 1e-3);
        b.rebalance();
    }
    EXPECT_LE(b.fractions(2)[0], 0.875 + 1e-12);
    EXPECT_GE(b.fractions(2)[1], 0.125 - 1e-12);
    // A new team size starts even again.
    EXPECT_EQ(b.fractions(3), (std::vector<double>{1.0 / 3, 1.0 / 3, 1.0 / 3}));
}

}  // namespace
}  // namespace tomodem
