// flag_aspherical_fits: the refined fit's misfit against the list's median,
// for beads large enough in voxels for the shape to show (tomodem/spheres.hpp).
#include <gtest/gtest.h>

#include "tomodem/spheres.hpp"

namespace tomodem {
namespace {

Bead bead(std::int64_t id, double r_um, double quality, BeadStatus status = BeadStatus::Auto) {
    Bead b;
    b.id = id;
    b.radius_um = r_um;
    b.quality = quality;
    b.status = status;
    return b;
}

// quality 0.52: misfit 0.92 (a sphere at the paper's noise); 0.37: misfit 1.70,
// 1.85 times it (the 4_5 phantom's ellipsoids at 68 voxels).
TEST(AsphericalFits, FlagsOnlyLargeAutoBeadsThatFitFarWorseThanTheMedian) {
    const double voxel = 4.0;
    BeadList beads;
    for (int i = 0; i < 10; ++i) beads.push_back(bead(i + 1, 270.0, 0.52));
    beads.push_back(bead(11, 270.0, 0.37));                        // 67 voxels, misfit 1.85 x: flagged
    beads.push_back(bead(12, 60.0, 0.37));                         // 15 voxels: shape not resolved, left
    beads.push_back(bead(13, 270.0, 0.37, BeadStatus::Merged));    // keeps its own status
    beads.push_back(bead(14, 270.0, 0.50));                        // misfit 1.09 x: a sphere
    beads.push_back(bead(15, 270.0, -1.0));                        // not refined
    EXPECT_EQ(flag_aspherical_fits(beads, voxel), 1u);
    for (const Bead& b : beads) {
        if (b.id == 11) {
            EXPECT_EQ(b.status, BeadStatus::Flagged);
            EXPECT_EQ(b.flag_reason, "aspherical");
        } else {
            EXPECT_NE(b.flag_reason, "aspherical") << "bead " << b.id;
        }
    }
    EXPECT_EQ(beads[12].status, BeadStatus::Merged);
}

TEST(AsphericalFits, TooFewRefinedBeadsForAMedianFlagNothing) {
    BeadList beads;
    for (int i = 0; i < 6; ++i) beads.push_back(bead(i + 1, 270.0, 0.52));
    beads.push_back(bead(7, 270.0, 0.30));
    EXPECT_EQ(flag_aspherical_fits(beads, 4.0), 0u);
    EXPECT_EQ(beads.back().status, BeadStatus::Auto);
}

}  // namespace
}  // namespace tomodem
