// The container walls in any frame: a bead settling into the hole's edge
// circle (two-point rim contact), and one running along the cylinder, give
// the same motion in an upright and in a tilted container (gravity tilted
// with it); a bead narrower than the hole falls through the tube and leaves.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "dem_test_util.hpp"

using namespace tomodem;
using namespace tomodem::test;

namespace {

using V = std::array<double, 3>;

Scene one_bead_hourglass(double hole, const V& centre, const V& velocity) {
    Scene s = hourglass(1, hole, 0.0, 0.02);
    s.phases = {{"run", 0.02, HoleState::Open}};
    s.gravity_m_s2 = {0, 0, -9.81};
    s.beads = {bead(1, centre[0], centre[1], centre[2], 275)};
    s.beads[0].velocity_um_s = velocity;
    return s;
}

void expect_same_motion(const Scene& upright, double tolerance_um) {
    const V k = {0.6, 0.8, 0.0}, origin = {100, -200, 1000};
    const double t = 20.0 * std::acos(-1.0) / 180.0;
    const SimulationResult a = simulate(upright), b = simulate(rotated(upright, k, t, origin));
    ASSERT_EQ(a.beads.size(), b.beads.size());
    for (std::size_t i = 0; i < a.beads.size(); ++i) {
        const Scene back = rotated([&] {
            Scene s = upright;
            s.beads = {a.beads[i]};
            return s;
        }(), k, t, origin);
        for (int d = 0; d < 3; ++d) EXPECT_NEAR(b.beads[i].centre_um[d], back.beads[0].centre_um[d], tolerance_um);
    }
}

TEST(Walls, BeadSettlesIntoTheHoleEdgeAlikeUprightAndTilted) {
    // A 275-um bead over a 150-um hole, 40 um off the axis: it drops onto the
    // edge circle and rocks on it towards the centre (rolling on the rim
    // dissipates little, so it takes a while).
    Scene s = one_bead_hourglass(150, {40, 0, 1400}, {0, 0, 0});
    s.phases[0].duration_s = 0.1;
    const SimulationResult r = simulate(s);
    ASSERT_EQ(r.beads.size(), 1u);
    const Bead& b = r.beads[0];
    const double rest_height = std::sqrt(275.0 * 275.0 - 150.0 * 150.0);  // touching the circle all round
    std::printf("on the rim after 0.1 s: %.3g um off the axis, %.4g um above the plane (all-round contact: %.4g), %.3g um/s\n",
                std::hypot(b.centre_um[0], b.centre_um[1]), b.centre_um[2] - 1000, rest_height,
                std::hypot(b.velocity_um_s[0], b.velocity_um_s[1], b.velocity_um_s[2]));
    EXPECT_LT(std::hypot(b.centre_um[0], b.centre_um[1]), 0.1);
    EXPECT_NEAR(b.centre_um[2] - 1000, rest_height, 1.0);
    EXPECT_LT(std::hypot(b.velocity_um_s[0], b.velocity_um_s[1], b.velocity_um_s[2]), 10.0);  // at rest
    expect_same_motion(s, 1e-3);
}

TEST(Walls, BeadRunningAlongTheCylinderAlikeUprightAndTilted) {
    Scene s = one_bead_hourglass(1000, {2500, 0, 1600}, {50000, 150000, 0});
    s.material.friction = 0.3;
    const SimulationResult r = simulate(s);
    const Bead& b = r.beads[0];
    EXPECT_LE(std::hypot(b.centre_um[0], b.centre_um[1]), 3000 - 275 + 1.0);  // held by the wall
    EXPECT_GT(b.centre_um[2], 1000);  // on the bottom
    expect_same_motion(s, 1e-3);
}

TEST(Walls, BeadNarrowerThanTheHoleFallsThroughTheTubeAndLeaves) {
    Scene s = one_bead_hourglass(300, {10, 0, 1500}, {0, 0, 0});
    s.phases = {{"run", 0.05, HoleState::Open}};
    const SimulationResult r = simulate(s);
    EXPECT_TRUE(r.beads.empty());
    ASSERT_EQ(r.discharged_ids.size(), 1u);
    EXPECT_EQ(r.discharged_ids[0], 1);
    // With the hole closed the shutter catches it and it stays in the tube.
    s.phases = {{"settle", 0.05, HoleState::Closed}};
    const SimulationResult c = simulate(s);
    ASSERT_EQ(c.beads.size(), 1u);
    EXPECT_NEAR(c.beads[0].centre_um[2], 0.0 + 275.0, 1.0);  // resting on the shutter, 1 mm below the bottom
}

}  // namespace
