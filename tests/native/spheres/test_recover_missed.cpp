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
    // Its start radius: the piece's largest inscribed ball, 7.5 voxels (bead
    // 4's ball and the voxel of margin about it cut into bead 3's 9), within
    // 0.6-1 of the reference radius given.
    EXPECT_NEAR(cand[0].radius_um, 4 * 7.5, 0.5 * 4);
    const BeadList cand_small_ref = uncovered_glass_candidates(binary, beads, 4 * 6.0);
    ASSERT_EQ(cand_small_ref.size(), 1u);
    EXPECT_DOUBLE_EQ(cand_small_ref[0].radius_um, 4 * 6.0);
    const BeadList cand_big_ref = uncovered_glass_candidates(binary, beads, 4 * 14.0);
    ASSERT_EQ(cand_big_ref.size(), 1u);
    EXPECT_DOUBLE_EQ(cand_big_ref[0].radius_um, 0.6 * 4 * 14.0);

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

// Several beads fitted as one (strong rings merge their region): the fit is
// far larger than the list's others, and a missed bead's candidate overlaps
// it. The candidate is kept and the oversized fit goes, its levels with it;
// the glass it covered is searched again, for the bead it sat on.
TEST(RecoverMissed, ACandidateReplacesAnOversizedFitItOverlaps) {
    // Twelve beads of 7 voxels in a 4 x 3 grid, touching in x.
    std::vector<testing::SynthBead> truth;
    for (int j = 0; j < 3; ++j)
        for (int i = 0; i < 4; ++i) truth.push_back({9.0 + 14.0 * i, 9.0 + 16.0 * j, 12.0, 7.0});
    testing::SynthOptions o;
    o.nx = 66, o.ny = 50, o.nz = 24;
    o.fringe = 10;
    const Volume<uint8_t> image = testing::to_u8(testing::render(truth, o, 4.0));
    const Volume<uint8_t> binary = testing::truth_binary(truth, o.nx, o.ny, o.nz, 4.0);
    RefineOptions ro;
    ro.detection_voxel_um = 4;
    BeadList beads;
    for (std::size_t b = 0; b < truth.size(); ++b) {
        if (b == 10 || b == 11) continue;  // missed
        const auto& t = truth[b];
        beads.push_back(Bead{static_cast<std::int64_t>(b + 1), {4 * t.x + 1.5, 4 * t.y - 1, 4 * t.z + 1}, 4 * t.r + 1});
    }
    RefineReport rep = refine_beads(image, beads, ro);
    ASSERT_EQ(rep.refined, 10u);
    // Bead 11 fitted as a ball of 1.7 of its radius (over the list's median
    // plus 4 robust sigma), covering it and half of bead 10.
    Bead big{12, {4 * truth[11].x, 4 * truth[11].y, 4 * truth[11].z}, 4 * 1.7 * truth[11].r};
    beads.push_back(big);
    for (std::vector<double>* v : {&rep.interior_level, &rep.exterior_level, &rep.blur_um, &rep.fringe_gray})
        v->push_back(v->front());
    auto refine = [&](BeadList& b, const RefineOptions& opt) { return refine_beads(image, b, opt); };
    std::size_t replaced = 0;
    const std::size_t added = recover_missed(beads, rep, binary, 4 * 7.0, 0.25, ro, refine, nullptr, &replaced);
    EXPECT_EQ(replaced, 1u);
    EXPECT_GE(added, 1u);
    ASSERT_EQ(rep.interior_level.size(), beads.size());
    EXPECT_EQ(rep.fringe_gray.size(), beads.size());
    bool big_left = false, found[2] = {false, false};
    for (const Bead& b : beads) {
        if (b.id == 12) big_left = true;
        for (std::size_t m = 0; m < 2; ++m) {
            const auto& t = truth[10 + m];
            if (std::hypot(b.centre_um[0] - 4 * t.x, b.centre_um[1] - 4 * t.y, b.centre_um[2] - 4 * t.z) < 0.3 * 4 &&
                std::abs(b.radius_um - 4 * t.r) < 0.3 * 4)
                found[m] = true;
        }
    }
    EXPECT_FALSE(big_left);
    EXPECT_TRUE(found[0]) << "the bead beside the oversized fit";
    EXPECT_TRUE(found[1]) << "the bead under it";
    EXPECT_EQ(added, 2u);
    EXPECT_EQ(beads.size(), 12u);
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

// Two touching beads nobody found leave one piece: it is taken apart into
// one candidate per bead, each at its bead's centre (the centroid lies on the
// contact, a radius from either). A single bead's piece stays one candidate.
TEST(RecoverMissed, APieceOfTwoTouchingBeadsGivesTwoCandidates) {
    const Volume<uint8_t> pair = testing::truth_binary({{20, 20, 15, 8}, {20, 20, 31, 8}}, 40, 40, 48, 4.0);
    const BeadList cand = uncovered_glass_candidates(pair, {}, 32.0);
    ASSERT_EQ(cand.size(), 2u);
    for (std::size_t b = 0; b < 2; ++b) {
        EXPECT_NEAR(cand[b].centre_um[0], 4 * 20.0, 4.0) << "candidate " << b;
        EXPECT_NEAR(cand[b].centre_um[1], 4 * 20.0, 4.0) << "candidate " << b;
        EXPECT_NEAR(cand[b].radius_um, 32.0, 4.0) << "candidate " << b;
    }
    const double z0 = std::min(cand[0].centre_um[2], cand[1].centre_um[2]);
    const double z1 = std::max(cand[0].centre_um[2], cand[1].centre_um[2]);
    EXPECT_NEAR(z0, 4 * 15.0, 4.0);
    EXPECT_NEAR(z1, 4 * 31.0, 4.0);
    // Apart from each other, two pieces, one candidate each; one bead alone, one.
    const Volume<uint8_t> apart = testing::truth_binary({{20, 20, 12, 8}, {20, 20, 34, 8}}, 40, 40, 48, 4.0);
    EXPECT_EQ(uncovered_glass_candidates(apart, {}, 32.0).size(), 2u);
    const Volume<uint8_t> one = testing::truth_binary({{20, 20, 20, 8}}, 40, 40, 48, 4.0);
    EXPECT_EQ(uncovered_glass_candidates(one, {}, 32.0).size(), 1u);
}

// The candidates in the glass the bright exclusion took: the pieces of the
// binary and the bright glass together that hold bright glass, started at
// their largest inscribed ball (a splash's glass beside the bead pulls the
// centroid off it); a piece of the binary alone is none (the first pass's).
// The plate's glass never reaches here: preprocess keeps bright glass above
// the plate's body only (PlateBody.BrightGlassLiesAboveIt).
TEST(RecoverMissed, BrightGlassCandidatesAreBallsAndStartInsideTheBead) {
    const Dims d{40, 40, 40};
    const Spacing s{4, 4, 4};
    Volume<uint8_t> binary(d, s, 0), bright(d, s, 0);
    const Volume<uint8_t> ball = testing::truth_binary({{20, 20, 20, 8}}, 40, 40, 40, 4.0);
    // The ball: its glass below x = 17 taken with a splash (a 4 x 6 x 6
    // block of glass next to it, x 8-11), the rest left in the binary.
    for (std::size_t k = 0; k < d.nz; ++k)
        for (std::size_t j = 0; j < d.ny; ++j)
            for (std::size_t i = 0; i < d.nx; ++i) {
                if (ball(i, j, k)) (i < 17 ? bright : binary)(i, j, k) = 255;
                if (i >= 8 && i < 12 && j >= 17 && j < 23 && k >= 17 && k < 23) bright(i, j, k) = 255;
            }
    // A piece of the binary alone, far from the bright glass.
    for (std::size_t k = 30; k < 38; ++k)
        for (std::size_t j = 30; j < 38; ++j)
            for (std::size_t i = 30; i < 38; ++i) binary(i, j, k) = 255;
    const BeadList cand = uncovered_glass_candidates(binary, {}, 32.0, 0.2, &bright);
    ASSERT_EQ(cand.size(), 1u);
    // The inscribed ball's centre, within a voxel of the bead's (the
    // piece's centroid lies 1.4 voxels off towards the splash).
    EXPECT_NEAR(cand[0].centre_um[0], 4 * 20.0, 4.0);
    EXPECT_NEAR(cand[0].centre_um[1], 4 * 20.0, 4.0);
    EXPECT_NEAR(cand[0].centre_um[2], 4 * 20.0, 4.0);
    EXPECT_NEAR(cand[0].radius_um, 32.0, 4.0);
    // Without bright glass, the binary's pieces (the ball's rest and the
    // block) as before; bright glass on another grid: none.
    EXPECT_EQ(uncovered_glass_candidates(binary, {}, 32.0).size(), 2u);
    EXPECT_EQ(uncovered_glass_candidates(binary, {}, 32.0, 0.2, &ball).size(), 1u);
    const Volume<uint8_t> other(Dims{10, 10, 10}, s, 255);
    EXPECT_TRUE(uncovered_glass_candidates(binary, {}, 32.0, 0.2, &other).empty());
}

}  // namespace
}  // namespace tomodem
