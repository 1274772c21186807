// The engine's fast paths must not change the physics (docs/dem.md,
// "Performance"): the one-thread path scatters each contact's impulses as it
// goes, the threaded path stores them and gathers per bead, and both must sum
// the same terms in the same order; the neighbour-list skin only decides how
// often the list is rebuilt, never which contacts act.
#include <gtest/gtest.h>

#include <cstring>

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

TEST(FastPaths, ScatterAndGatherGiveTheSameBitsOnADischargingPack) {
    const Scene s = discharging_pack();
    SimulationOptions one, two;
    one.threads = 1;
    two.threads = 2;
    two.parallel_min_contacts = 0;  // force the stored-and-gathered path
    const SimulationResult a = simulate(s, one, {}), b = simulate(s, two, {});
    ASSERT_GT(a.discharged_ids.size(), 0u);  // the case of interest: beads leave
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

}  // namespace
}  // namespace tomodem
