// The bead editor's native work (tomodem/bead_edit.hpp) on small synthetic
// tomographs with known beads: split of fused beads, merge of an
// over-segmented label image, re-fit of one bead, and the refusals.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "spheres/synthetic.hpp"
#include "tomodem/bead_edit.hpp"
#include "tomodem/distance.hpp"

namespace tomodem {
namespace {

using testing::render;
using testing::SynthBead;
using testing::SynthOptions;

constexpr double kVox = 4.0;  // um per voxel, the phantoms' scale

double dist_vox(const Bead& b, const SynthBead& t) {
    return std::hypot(b.centre_um[0] / kVox - t.x, b.centre_um[1] / kVox - t.y, b.centre_um[2] / kVox - t.z);
}

Bead bead(std::int64_t id, std::array<double, 3> c, double r, BeadStatus s = BeadStatus::Auto, std::string reason = "") {
    Bead b;
    b.id = id;
    b.centre_um = c;
    b.radius_um = r;
    b.status = s;
    b.flag_reason = std::move(reason);
    return b;
}

std::string temp_path(const std::string& name) { return std::string(TOMODEM_BINARY_DIR) + "/" + name; }

// Two beads of radius 8 voxels fused by a 1.5-voxel overlap (a contact the
// detection's watershed did not cut), listed as one flagged bead, and a
// neighbour the split must leave alone; the paper's noise (sigma 14, contrast 15).
struct FusedScene {
    std::vector<SynthBead> truth{{20, 20, 20, 8}, {34.5, 20, 20.5, 8}, {27, 21, 35, 6.5}};
    Volume<float> gray;
    BeadList beads;
    explicit FusedScene(std::size_t nx = 56) {
        SynthOptions o;
        o.nx = nx, o.ny = 40, o.nz = 46;
        gray = render(truth, o, kVox);
        // The detection's view of the pair: one sphere of their volume at their centroid.
        const double v = 2 * std::pow(8.0, 3);
        beads.push_back(bead(5, {27.25 * kVox, 20 * kVox, 20.25 * kVox}, std::cbrt(v) * kVox, BeadStatus::Flagged,
                             "under_segmented"));
        beads.push_back(bead(9, {27 * kVox, 21 * kVox, 35 * kVox}, 6.5 * kVox));
    }
};

TEST(SplitBead, TwoFusedBeadsGiveBothCentresAndLeaveTheNeighbour) {
    FusedScene s;
    const auto [lo, hi] = split_block_box(s.beads[0], s.gray.spacing(), {});
    const SplitResult r = split_bead(crop_gray_block(s.gray, lo, hi), s.beads, 5, 2);
    ASSERT_EQ(r.parts.size(), 2u);
    EXPECT_EQ(r.report.method, "watershed");
    EXPECT_EQ(r.parts[0].id, 5);
    EXPECT_EQ(r.parts[1].id, 10);  // the next free id
    EXPECT_EQ(r.report.refined, 2u);
    for (const Bead& b : r.parts) {
        EXPECT_EQ(b.status, BeadStatus::Split);
        EXPECT_TRUE(b.flag_reason.empty());
    }
    // Each true bead has one part within 0.5 voxel of its centre and 0.5 voxel of its radius.
    for (int t = 0; t < 2; ++t) {
        const Bead& near = dist_vox(r.parts[0], s.truth[t]) < dist_vox(r.parts[1], s.truth[t]) ? r.parts[0] : r.parts[1];
        std::printf("truth %d: centre error %.3f voxel, radius error %+.3f voxel\n", t, dist_vox(near, s.truth[t]),
                    near.radius_um / kVox - s.truth[t].r);
        EXPECT_LT(dist_vox(near, s.truth[t]), 0.5);
        EXPECT_NEAR(near.radius_um / kVox, s.truth[t].r, 0.5);
    }
    EXPECT_GT(dist_vox(r.parts[0], s.truth[2]), 10.0);  // nothing of the neighbour
    EXPECT_GT(dist_vox(r.parts[1], s.truth[2]), 10.0);
}

TEST(SplitBead, FromTheTiffByBlockEqualsInMemory) {
    FusedScene s(100);  // wider than the bead's block
    const auto g8 = testing::to_u8(s.gray);
    const std::string path = temp_path("split_bead_test.tif");
    write_tiff(path, g8);
    Volume<float> gf(g8.dims(), g8.spacing());
    for (std::size_t p = 0; p < g8.size(); ++p) gf.data()[p] = g8.data()[p];
    const auto [lo, hi] = split_block_box(s.beads[0], gf.spacing(), {});
    const SplitResult a = split_bead(crop_gray_block(gf, lo, hi), s.beads, 5, 2);
    const SplitResult b = split_bead_from_tiff(path, gf.spacing(), s.beads, 5, 2);
    std::remove(path.c_str());
    ASSERT_EQ(a.parts.size(), 2u);
    ASSERT_EQ(b.parts.size(), 2u);
    for (int p = 0; p < 2; ++p) {
        EXPECT_EQ(a.parts[p].centre_um, b.parts[p].centre_um);
        EXPECT_EQ(a.parts[p].radius_um, b.parts[p].radius_um);
    }
    EXPECT_LT(b.report.block.count(), g8.size());  // a block, not the stack
}

TEST(SplitBead, WithoutRefinementThePartsAreTheirVolumeEquivalentSpheres) {
    FusedScene s;
    SplitOptions o;
    o.refine = false;
    const auto [lo, hi] = split_block_box(s.beads[0], s.gray.spacing(), o);
    const SplitResult r = split_bead(crop_gray_block(s.gray, lo, hi), s.beads, 5, 2, o);
    ASSERT_EQ(r.parts.size(), 2u);
    EXPECT_EQ(r.report.refined, 0u);
    for (const Bead& b : r.parts) EXPECT_LT(b.quality, 0);
    // The cut along the neck: each centroid within 1 voxel of its bead.
    for (int t = 0; t < 2; ++t)
        EXPECT_LT(std::min(dist_vox(r.parts[0], s.truth[t]), dist_vox(r.parts[1], s.truth[t])), 1.0);
}

TEST(SplitBead, RefusesUnknownIdTooFewPartsAndABeadOutsideTheImage) {
    FusedScene s;
    const GrayBlock whole = crop_gray_block(s.gray, {0, 0, 0}, {1000, 1000, 1000});
    EXPECT_THROW(split_bead(whole, s.beads, 77, 2), InvalidInput);
    EXPECT_THROW(split_bead(whole, s.beads, 5, 1), InvalidInput);
    BeadList out = s.beads;
    out.push_back(bead(12, {-40.0, 80.0, 80.0}, 20.0));
    EXPECT_THROW(split_bead(whole, out, 12, 2), InvalidInput);
    const std::string path = temp_path("split_bead_outside.tif");
    write_tiff(path, testing::to_u8(s.gray));
    try {
        split_bead_from_tiff(path, s.gray.spacing(), out, 12, 2);
        ADD_FAILURE() << "a bead outside the image was split";
    } catch (const InvalidInput& e) {
        EXPECT_NE(std::string(e.what()).find("outside the image"), std::string::npos) << e.what();
    }
    std::remove(path.c_str());
}

TEST(SplitBead, ARegionWithoutGlassIsAClearError) {
    FusedScene s;
    // A bead listed where the image holds only air (and a far neighbour's edge).
    BeadList b = s.beads;
    b.push_back(bead(20, {48 * kVox, 34 * kVox, 38 * kVox}, 6 * kVox));
    const GrayBlock whole = crop_gray_block(s.gray, {0, 0, 0}, {1000, 1000, 1000});
    try {
        split_bead(whole, b, 20, 2);
        ADD_FAILURE() << "an empty region was split";
    } catch (const InvalidInput& e) {
        EXPECT_NE(std::string(e.what()).find("empty region"), std::string::npos) << e.what();
    }
}

TEST(SplitBead, FusedBeadsAtTheBrightWallWithTheContainerGiven) {
    // Two beads of radius 7 voxels, fused, one voxel from the container wall (gray 200,
    // brighter than glass), the wall 28 voxels from the axis.
    SynthOptions o;
    o.nx = o.ny = 64, o.nz = 40;
    o.wall_r = 28;
    const std::vector<SynthBead> truth{{50.83, 38.75, 20, 7}, {50.83, 25.25, 20.5, 7}};
    const Volume<float> gray = render(truth, o, kVox);
    BeadList beads{bead(3, {50.83 * kVox, 32 * kVox, 20.25 * kVox}, std::cbrt(2 * 343.0) * kVox, BeadStatus::Flagged)};
    Container c;
    c.axis_point_um = {32 * kVox, 32 * kVox, 0};
    c.radius_um = 28 * kVox;
    c.bottom_point_um = {32 * kVox, 32 * kVox, -400};
    SplitOptions so;
    so.container = c;
    const auto [lo, hi] = split_block_box(beads[0], gray.spacing(), so);
    const SplitResult r = split_bead(crop_gray_block(gray, lo, hi), beads, 3, 2, so);
    ASSERT_EQ(r.parts.size(), 2u);
    for (int t = 0; t < 2; ++t) {
        const Bead& near = dist_vox(r.parts[0], truth[t]) < dist_vox(r.parts[1], truth[t]) ? r.parts[0] : r.parts[1];
        std::printf("at the wall, truth %d: centre error %.3f voxel, radius error %+.3f voxel\n", t,
                    dist_vox(near, truth[t]), near.radius_um / kVox - truth[t].r);
        EXPECT_LT(dist_vox(near, truth[t]), 0.5);
        EXPECT_NEAR(near.radius_um / kVox, truth[t].r, 0.5);
    }
}

using testing::distance_of;
using testing::paint_ball;

// A ball cut in two halves (labels 3 and 4) and a whole ball (label 7).
LabelVolume over_segmented() {
    const Dims d{60, 30, 30};
    LabelVolume L(d, Spacing{2, 2, 2}, 0u);
    paint_ball(L, 15, 15, 15, 10, 3);
    for (std::size_t k = 15; k < 30; ++k)
        for (std::size_t j = 0; j < 30; ++j)
            for (std::size_t i = 0; i < 30; ++i)
                if (L(i, j, k)) L(i, j, k) = 4;
    paint_ball(L, 44, 15, 15, 9, 7);
    return L;
}

TEST(MergeSpheres, MergesTheHalvesAndKeepsEveryOtherBeadOfTheList) {
    LabelVolume L = over_segmented();
    const auto d = distance_of(L);
    BeadList in{bead(3, {30, 30, 20}, 14), bead(4, {30, 30, 40}, 14), bead(7, {88.1, 30.2, 29.9}, 18.3, BeadStatus::Manual),
                bead(11, {100, 50, 50}, 5, BeadStatus::Manual)};
    const MergeResult r = merge_over_segmentation(L, d, &in);
    ASSERT_EQ(r.beads.size(), 3u);
    EXPECT_EQ(r.report.groups, 1u);
    EXPECT_EQ(r.report.removed, 1u);
    EXPECT_EQ(r.beads[0].id, 3);
    EXPECT_EQ(r.beads[0].status, BeadStatus::Merged);
    EXPECT_NEAR(r.beads[0].radius_um, 20.0, 0.2);       // 1 % of the ball
    EXPECT_NEAR(r.beads[0].centre_um[2], 30.0, 0.1);
    EXPECT_NEAR(r.beads[0].centre_um[0], 30.0, 0.1);
    // Beads not merged are written exactly as they were read.
    EXPECT_EQ(r.beads[1].id, 7);
    EXPECT_EQ(r.beads[1].radius_um, 18.3);
    EXPECT_EQ(r.beads[1].status, BeadStatus::Manual);
    EXPECT_EQ(r.beads[2].id, 11);
}

TEST(MergeSpheres, WithoutAListGivesTheFitOfEveryMergedRegion) {
    LabelVolume L = over_segmented();
    const auto d = distance_of(L);
    const MergeResult r = merge_over_segmentation(L, d);
    ASSERT_EQ(r.beads.size(), 2u);
    EXPECT_EQ(r.report.regions, 3u);
    EXPECT_EQ(r.report.groups, 1u);
    EXPECT_EQ(r.beads[0].status, BeadStatus::Merged);
    EXPECT_NEAR(r.beads[0].radius_um, 20.0, 0.2);
    EXPECT_EQ(r.beads[1].status, BeadStatus::Auto);
    EXPECT_NEAR(r.beads[1].radius_um, 18.0, 0.2);
}

TEST(MergeSpheres, TwoTouchingBeadsAreNotMerged) {
    const Dims d{50, 26, 26};
    LabelVolume L(d, Spacing{1, 1, 1}, 0u);
    paint_ball(L, 14, 13, 13, 10, 1);
    paint_ball(L, 34, 13, 13, 10, 2);  // centres 2 r apart: a contact, not one bead
    const MergeResult r = merge_over_segmentation(L, distance_of(L));
    EXPECT_EQ(r.beads.size(), 2u);
    EXPECT_EQ(r.report.groups, 0u);
}

TEST(RefineOneBead, FitsThatBeadAndLeavesTheOthersUntouched) {
    SynthOptions o;
    o.nx = o.ny = 40;
    o.nz = 48;
    o.fringe = 10;
    const std::vector<SynthBead> t{{12, 12, 14, 8}, {28.3, 27, 15, 8.5}, {20, 20, 34, 9}};
    const auto g = testing::to_u8(render(t, o, kVox));
    BeadList beads;
    for (std::size_t i = 0; i < t.size(); ++i)
        beads.push_back(bead(std::int64_t(i + 1), {kVox * t[i].x + 5, kVox * t[i].y - 4, kVox * t[i].z + 3}, kVox * t[i].r + 4,
                             BeadStatus::Manual));
    const std::string path = temp_path("refine_one_test.tif");
    write_tiff(path, g);
    BeadList a = beads;
    const RefineReport r = refine_one_bead_from_tiff(path, g.spacing(), a, 2, {});
    std::remove(path.c_str());
    EXPECT_EQ(r.refined, 1u);
    std::printf("bead 2: centre error %.3f voxel, radius error %+.3f voxel (start 1.8 voxel off, radius +1 voxel)\n",
                dist_vox(a[1], t[1]), a[1].radius_um / kVox - t[1].r);
    EXPECT_LT(dist_vox(a[1], t[1]), 0.3);
    EXPECT_NEAR(a[1].radius_um / kVox, t[1].r, 0.25);
    EXPECT_EQ(a[1].status, BeadStatus::Manual);
    EXPECT_GE(a[1].quality, 0.0);
    for (int i : {0, 2}) {
        EXPECT_EQ(a[i].centre_um, beads[i].centre_um);
        EXPECT_EQ(a[i].radius_um, beads[i].radius_um);
    }
    EXPECT_THROW(refine_one_bead_from_tiff(path, g.spacing(), a, 2, {}), Error);  // the file is gone
    Volume<float> gf(g.dims(), g.spacing());
    for (std::size_t p = 0; p < g.size(); ++p) gf.data()[p] = g.data()[p];
    BeadList b = beads;
    EXPECT_THROW(refine_one_bead(crop_gray_block(gf, {0, 0, 0}, {99, 99, 99}), b, 8, {}), InvalidInput);
    b.push_back(bead(8, {500, 20, 20}, 30));
    EXPECT_THROW(refine_one_bead(crop_gray_block(gf, {0, 0, 0}, {99, 99, 99}), b, 8, {}), InvalidInput);
}

}  // namespace
}  // namespace tomodem
