// The recovery of missed beads (spheres/recover_missed.cpp): the glass the
// refined beads leave uncovered, in bead-sized pieces, fitted as beads with
// the found ones held.
#include <gtest/gtest.h>

#include "spheres/synthetic.hpp"
#include "tomodem/spheres.hpp"

namespace tomodem {
namespace {

// Four beads in an 8-bit 40 x 40 x 64 image of 4 um voxels (as test_fit's).
const std::vector<testing::SynthBead> kTruth{{12, 12, 14, 8}, {28, 27, 15, 8.5}, {20, 20, 40, 9}, {12, 28, 50, 7.5}};

Bead start_of(std::size_t i) {
    const auto& b = kTruth[i];
    return Bead{static_cast<std::int64_t>(i + 1), {4 * b.x + 2, 4 * b.y - 1.5, 4 * b.z + 1}, 4 * b.r + 2};
}

TEST(RecoverMissed, FindsTheBeadTheListLacksAndHoldsTheOthers) {
    testing::SynthOptions o;
    o.nx = o.ny = 40;
    o.nz = 64;
    o.fringe = 10;
    const Volume<uint8_t> image = testing::to_u8(testing::render(kTruth, o, 4.0));
    const Volume<uint8_t> binary = testing::truth_binary(kTruth, 40, 40, 64, 4.0);
    RefineOptions ro;
    ro.detection_voxel_um = 4;
    BeadList beads{start_of(0), start_of(1), start_of(3)};  // bead 3 missed
    RefineReport rep = refine_beads(image, beads, ro);
    ASSERT_EQ(rep.refined, 3u);
    const BeadList found = beads;

    // The candidates: one piece, bead 3's glass, at its centre to within a voxel.
    const BeadList cand = uncovered_glass_candidates(binary, beads, 4 * 8.5);
    ASSERT_EQ(cand.size(), 1u);
    EXPECT_NEAR(cand[0].centre_um[0], 4 * 20.0, 4.0);
    EXPECT_NEAR(cand[0].centre_um[1], 4 * 20.0, 4.0);
    EXPECT_NEAR(cand[0].centre_um[2], 4 * 40.0, 4.0);
    // Its start radius: the piece's volume-equivalent one (the whole bead,
    // 9 voxels), at most the reference radius given (8.5 voxels).
    EXPECT_DOUBLE_EQ(cand[0].radius_um, 4 * 8.5);
    const BeadList cand_big_ref = uncovered_glass_candidates(binary, beads, 4 * 12.0);
    ASSERT_EQ(cand_big_ref.size(), 1u);
    EXPECT_NEAR(cand_big_ref[0].radius_um, 4 * 9.0, 0.5 * 4);

    int calls = 0;
    auto refine = [&](BeadList& b, const RefineOptions& opt) {
        ++calls;
        EXPECT_EQ(opt.held, &rep);
        return refine_beads(image, b, opt);
    };
    const std::size_t added = recover_missed(beads, rep, binary, 4 * 8.5, 0.25, ro, refine);
    EXPECT_EQ(calls, 1);
    ASSERT_EQ(added, 1u);
    ASSERT_EQ(beads.size(), 4u);
    ASSERT_EQ(rep.interior_level.size(), 4u);
    EXPECT_EQ(rep.refined, 4u);
    for (std::size_t b = 0; b < 3; ++b) {  // held: exactly as found
        EXPECT_EQ(beads[b].centre_um, found[b].centre_um) << "bead " << b;
        EXPECT_EQ(beads[b].radius_um, found[b].radius_um) << "bead " << b;
    }
    const Bead& r = beads[3];
    EXPECT_EQ(r.id, 5);  // after the largest id (4)
    EXPECT_NEAR(r.radius_um, 4 * 9.0, 0.25 * 4);
    EXPECT_NEAR(r.centre_um[0], 4 * 20.0, 0.3 * 4);
    EXPECT_NEAR(r.centre_um[1], 4 * 20.0, 0.3 * 4);
    EXPECT_NEAR(r.centre_um[2], 4 * 40.0, 0.3 * 4);
    EXPECT_TRUE(std::isfinite(rep.interior_level[3]));

    // Nothing left uncovered: no candidate, no refinement, the list unchanged.
    const BeadList all = beads;
    calls = 0;
    EXPECT_EQ(recover_missed(beads, rep, binary, 4 * 8.5, 0.25, ro, refine), 0u);
    EXPECT_EQ(calls, 0);
    EXPECT_EQ(beads.size(), all.size());
}

TEST(RecoverMissed, IgnoresPiecesSmallerThanAFifthOfABead) {
    Volume<uint8_t> binary(Dims{30, 30, 30}, Spacing{4, 4, 4}, 0);
    // A 3 x 3 x 3 speck (27 voxels) against a bead of radius 8 voxels (2145).
    for (std::size_t k = 10; k < 13; ++k)
        for (std::size_t j = 10; j < 13; ++j)
            for (std::size_t i = 10; i < 13; ++i) binary(i, j, k) = 255;
    EXPECT_TRUE(uncovered_glass_candidates(binary, {}, 32.0).empty());
    // A whole ball of that radius is one candidate; covered by a bead, none.
    const Volume<uint8_t> ball = testing::truth_binary({{15, 15, 15, 8}}, 30, 30, 30, 4.0);
    EXPECT_EQ(uncovered_glass_candidates(ball, {}, 32.0).size(), 1u);
    const BeadList on{Bead{1, {60, 60, 60}, 32}};
    EXPECT_TRUE(uncovered_glass_candidates(ball, on, 32.0).empty());
    EXPECT_TRUE(uncovered_glass_candidates(Volume<uint8_t>(), {}, 32.0).empty());
}

}  // namespace
}  // namespace tomodem
