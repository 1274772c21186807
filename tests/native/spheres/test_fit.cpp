// Regions to spheres: statistics, merge of over-segmentation, split of
// under-segmentation, and the refinement model.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "spheres/synthetic.hpp"
#include "tomodem/distance.hpp"
#include "tomodem/preprocess.hpp"
#include "tomodem/spheres.hpp"

namespace tomodem {
namespace {

using testing::ball_labels;
using testing::distance_of;

TEST(RegionStatistics, BallGivesVolumeEquivalentRadiusAndCentroid) {
    const auto L = ball_labels(Dims{30, 30, 30}, 15.2, 14.7, 15.0, 10.0, 1, Spacing{2, 2, 2});
    const auto st = region_statistics(L, distance_of(L));
    ASSERT_EQ(st.size(), 1u);
    EXPECT_NEAR(st[0].r_eq_um, 20.0, 0.2);  // 1 %
    EXPECT_NEAR(st[0].centroid_um[0], 30.4, 0.1);
    EXPECT_NEAR(st[0].centroid_um[1], 29.4, 0.1);
    EXPECT_NEAR(st[0].aspect, 1.0, 0.02);
    EXPECT_NEAR(st[0].max_distance_um, 20.0, 2.1);
    EXPECT_FALSE(st[0].touches_border);
}

TEST(FitSpheres, MergesTwoHalvesOfOneBead) {
    auto L = ball_labels(Dims{30, 30, 30}, 15, 15, 15, 10, 1);
    for (std::size_t k = 15; k < 30; ++k)
        for (std::size_t j = 0; j < 30; ++j)
            for (std::size_t i = 0; i < 30; ++i)
                if (L(i, j, k)) L(i, j, k) = 2;
    const auto d = distance_of(L);
    const auto r = fit_spheres(L, d, {.h_um = 3});
    ASSERT_EQ(r.beads.size(), 1u);
    EXPECT_EQ(r.beads[0].status, BeadStatus::Merged);
    EXPECT_NEAR(r.beads[0].radius_um, 10.0, 0.1);
    EXPECT_NEAR(r.beads[0].centre_um[2], 15.0, 0.05);
    EXPECT_EQ(r.report.merged, 1u);
}

TEST(FitSpheres, SplitsTwoBeadsLabelledAsOne) {
    // Two balls whose neck is shallower than the h that made the labels.
    const Dims d{48, 28, 28};
    auto L = ball_labels(d, 16, 14, 14, 9, 1);
    const auto R = ball_labels(d, 31, 14, 14, 9, 1);
    for (std::size_t p = 0; p < L.size(); ++p) L.data()[p] |= R.data()[p];
    const auto dist = distance_of(L);
    SphereFitOptions o;
    o.h_um = 8;
    o.reference_volume_um3 = 4.0 / 3.0 * std::numbers::pi * 729;
    const auto r = fit_spheres(L, dist, o);
    ASSERT_EQ(r.beads.size(), 2u);
    for (const Bead& b : r.beads) {
        EXPECT_EQ(b.status, BeadStatus::Split);
        EXPECT_NEAR(b.radius_um, 9.0, 0.6);
    }
    EXPECT_NEAR(std::min(r.beads[0].centre_um[0], r.beads[1].centre_um[0]), 16.0, 0.8);
    EXPECT_EQ(r.report.split, 1u);
}

TEST(FitSpheres, FlagsWhatItCannotSplit) {
    // A long rod is neither one bead nor several.
    LabelVolume L(Dims{50, 12, 12}, Spacing{}, 0u);
    for (std::size_t k = 3; k < 9; ++k)
        for (std::size_t j = 3; j < 9; ++j)
            for (std::size_t i = 3; i < 47; ++i) L(i, j, k) = 1;
    SphereFitOptions o;
    o.h_um = 2;
    o.reference_volume_um3 = 500;  // the rod holds three beads' volume
    const auto r = fit_spheres(L, distance_of(L), o);
    ASSERT_EQ(r.beads.size(), 1u);
    EXPECT_EQ(r.beads[0].status, BeadStatus::Flagged);
    EXPECT_EQ(r.beads[0].flag_reason, "under_segmented");
}

TEST(BlurredBall, HoldsTheBallVolumeAndHalfLevelShift) {
    // Integral of the blurred indicator over space is the ball's volume.
    const double R = 10, s = 1.5;
    double vol = 0;
    for (double rho = 0.0005; rho < 20; rho += 0.001) vol += 4 * std::numbers::pi * rho * rho * blurred_ball(rho, R, s) * 0.001;
    EXPECT_NEAR(vol, 4.0 / 3.0 * std::numbers::pi * R * R * R, 0.5);
    // The 50 % level of a blurred sphere lies s^2/R inside its surface.
    EXPECT_NEAR(blurred_ball(R - s * s / R, R, s), 0.5, 0.003);
}

// Four beads in an 8-bit 40 x 40 x 64 image of 4 um voxels, and starts a
// few um off each (a detection at 8 um).
struct FourBeads {
    std::vector<testing::SynthBead> truth{{12, 12, 14, 8}, {28, 27, 15, 8.5}, {20, 20, 40, 9}, {12, 28, 50, 7.5}};
    Volume<uint8_t> image;
    BeadList starts;
    FourBeads() {
        testing::SynthOptions o;
        o.nx = o.ny = 40;
        o.nz = 64;
        o.fringe = 10;
        image = testing::to_u8(testing::render(truth, o, 4.0));
        for (std::size_t i = 0; i < truth.size(); ++i) {
            const auto& b = truth[i];
            starts.push_back(Bead{static_cast<std::int64_t>(i + 1), {4 * b.x + 2, 4 * b.y - 1.5, 4 * b.z + 1}, 4 * b.r + 2});
        }
    }
};

TEST(Refine, StreamingFromTiffEqualsInMemory) {
    const FourBeads f;
    const auto& t = f.truth;
    const auto& g = f.image;
    const BeadList& beads = f.starts;
    const std::string path = std::string(TOMODEM_BINARY_DIR) + "/refine_stream_test.tif";
    write_tiff(path, g);
    BeadList a = beads, b = beads;
    RefineOptions ro;
    ro.detection_voxel_um = 8;
    const auto ra = refine_beads(g, a, ro);
    ro.slab_memory_mb = 0.05;  // a window of a few slices: several slabs
    const auto rb = refine_beads_from_tiff(path, g.spacing(), b, ro);
    EXPECT_EQ(ra.refined, 4u);
    EXPECT_GT(rb.slabs_read, 1u);
    for (std::size_t i = 0; i < a.size(); ++i) {
        EXPECT_EQ(a[i].centre_um, b[i].centre_um);
        EXPECT_EQ(a[i].radius_um, b[i].radius_um);
        EXPECT_NEAR(a[i].radius_um, 4 * t[i].r, 0.25 * 4);
        EXPECT_NEAR(a[i].centre_um[0], 4 * t[i].x, 0.3 * 4);
    }
    std::remove(path.c_str());
}

// The streaming refinement keeps the file's own voxels and takes each
// sample's ring offset as it reads it; that must give exactly the samples of
// the ring-corrected float image (subtract_rings), so the same fits.
TEST(Refine, StreamingRingCorrectionEqualsACorrectedImage) {
    const FourBeads f;
    const auto& g = f.image;
    RingProfile rp;  // rings about the image centre on slices 0..47, none above
    rp.centre_x_um = 80, rp.centre_y_um = 81, rp.bin_um = 3, rp.bins = 40, rp.nz = 48, rp.slice_um = 4;
    rp.offset.resize(rp.nz * rp.bins);
    for (std::size_t k = 0; k < rp.nz; ++k)
        for (std::size_t b = 0; b + 1 < rp.bins; ++b) rp.offset[k * rp.bins + b] = float(6.0 * std::sin(0.7 * double(b) + 0.1 * double(k)));
    Volume<float> corrected(g.dims(), g.spacing());
    std::copy(g.values().begin(), g.values().end(), corrected.values().begin());
    subtract_rings(corrected, rp);
    const BeadList& beads = f.starts;
    const std::string path = std::string(TOMODEM_BINARY_DIR) + "/refine_stream_rings_test.tif";
    write_tiff(path, g);
    BeadList a = beads, b = beads, c = beads;
    RefineOptions ro;
    ro.detection_voxel_um = 8;
    refine_beads(corrected, a, ro);
    ro.rings = &rp;
    ro.slab_memory_mb = 0.05;
    const auto rb = refine_beads_from_tiff(path, g.spacing(), b, ro);
    EXPECT_GT(rb.slabs_read, 1u);
    ro.rings = nullptr;
    refine_beads_from_tiff(path, g.spacing(), c, ro);
    bool rings_moved_a_fit = false;
    for (std::size_t i = 0; i < a.size(); ++i) {
        EXPECT_EQ(a[i].centre_um, b[i].centre_um) << "bead " << i + 1;
        EXPECT_EQ(a[i].radius_um, b[i].radius_um) << "bead " << i + 1;
        rings_moved_a_fit = rings_moved_a_fit || c[i].centre_um != b[i].centre_um;
    }
    EXPECT_TRUE(rings_moved_a_fit);  // the offsets are large enough to matter
    std::remove(path.c_str());
}

// The coarse round (RefineOptions::coarse): each bead is fitted on the
// half-scale block means first, and the full-resolution rounds start from
// that fit. Starts within a coarse voxel are kept and end as accurate as
// without the round; a start two coarse voxels off moves more than that,
// is not kept, and the bead is refined from its start as before. The
// streaming refinement gives the same bits with the round.
TEST(Refine, CoarseRoundStartsTheFullResolutionFit) {
    const FourBeads f;
    const auto& t = f.truth;
    const Volume<float> coarse = downsample_mean(f.image, 2);  // 8 um voxels
    ASSERT_EQ(coarse.spacing().x, 8.0);
    RefineOptions ro;
    ro.detection_voxel_um = 8;
    ro.coarse = &coarse;
    BeadList a = f.starts;
    const auto ra = refine_beads(f.image, a, ro);
    EXPECT_EQ(ra.refined, 4u);
    EXPECT_EQ(ra.coarse_kept, 4u);
    BeadList far = f.starts;
    far[2].centre_um[0] += 16;  // two coarse voxels off
    const auto rf = refine_beads(f.image, far, ro);
    EXPECT_EQ(rf.coarse_kept, 3u);
    ro.coarse = nullptr;
    BeadList plain = f.starts;
    const auto rp = refine_beads(f.image, plain, ro);
    EXPECT_EQ(rp.coarse_kept, 0u);
    for (std::size_t i = 0; i < a.size(); ++i) {
        for (const BeadList* l : {&a, &far, &plain}) {
            const Bead& b = (*l)[i];
            EXPECT_NEAR(b.radius_um, 4 * t[i].r, 0.25 * 4) << "bead " << i + 1;
            EXPECT_NEAR(b.centre_um[0], 4 * t[i].x, 0.3 * 4) << "bead " << i + 1;
            EXPECT_NEAR(b.centre_um[1], 4 * t[i].y, 0.3 * 4) << "bead " << i + 1;
            EXPECT_NEAR(b.centre_um[2], 4 * t[i].z, 0.3 * 4) << "bead " << i + 1;
        }
        // With or without the round, the same fit within a twentieth of a voxel.
        EXPECT_NEAR(a[i].radius_um, plain[i].radius_um, 0.2) << "bead " << i + 1;
    }
    const std::string path = std::string(TOMODEM_BINARY_DIR) + "/refine_coarse_test.tif";
    write_tiff(path, f.image);
    ro.coarse = &coarse;
    ro.slab_memory_mb = 0.05;
    BeadList s = f.starts;
    const auto rs = refine_beads_from_tiff(path, f.image.spacing(), s, ro);
    EXPECT_EQ(rs.coarse_kept, 4u);
    for (std::size_t i = 0; i < a.size(); ++i) {
        EXPECT_EQ(s[i].centre_um, a[i].centre_um) << "bead " << i + 1;
        EXPECT_EQ(s[i].radius_um, a[i].radius_um) << "bead " << i + 1;
    }
    std::remove(path.c_str());
}

TEST(Refine, RejectsBadBeads) {
    Volume<uint8_t> g(Dims{10, 10, 10}, Spacing{}, 145);
    BeadList b{Bead{1, {5, 5, 5}, -1.0}};
    EXPECT_THROW(refine_beads(g, b), InvalidInput);
}

}  // namespace
}  // namespace tomodem

namespace tomodem {
namespace {

// Two beads pressed together and against a wall (both cut flat by it) whose
// neck is too shallow for any re-flooding h: split by their inscribed spheres.
TEST(FitSpheres, SplitsAPairPressedAgainstTheWallByInscribedSpheres) {
    const Dims d{44, 28, 28};
    auto L = ball_labels(d, 15, 14, 14, 9, 1);
    const auto R = ball_labels(d, 28, 14, 14, 9, 1);  // 13 apart: pressed 5 voxels into each other
    for (std::size_t p = 0; p < L.size(); ++p) L.data()[p] |= R.data()[p];
    for (std::size_t k = 0; k < d.nz; ++k)  // the wall: nothing at y >= 19
        for (std::size_t j = 19; j < d.ny; ++j)
            for (std::size_t i = 0; i < d.nx; ++i) L(i, j, k) = 0;
    const auto dist = distance_of(L);
    SphereFitOptions o;
    o.h_um = 40;  // re-flooding with h/2, h/4, h/8 cannot split this neck
    o.reference_volume_um3 = 4.0 / 3.0 * std::numbers::pi * 729;
    const auto r = fit_spheres(L, dist, o);
    ASSERT_EQ(r.beads.size(), 2u);
    EXPECT_EQ(r.report.split, 1u);
    const auto& a = r.beads[0].centre_um[0] < r.beads[1].centre_um[0] ? r.beads[0] : r.beads[1];
    const auto& b = r.beads[0].centre_um[0] < r.beads[1].centre_um[0] ? r.beads[1] : r.beads[0];
    EXPECT_EQ(a.status, BeadStatus::Split);
    EXPECT_EQ(b.status, BeadStatus::Split);
    EXPECT_NEAR(a.centre_um[0], 15.0, 1.0);
    EXPECT_NEAR(b.centre_um[0], 28.0, 1.0);
    EXPECT_NEAR(a.radius_um, b.radius_um, 0.5);  // symmetric pair, symmetric cut
}

// A region holding one bead and a piece of its neighbour (whose distance map
// rises into the neighbour, so it has no inscribed sphere of its own): cut
// back towards the bead's inscribed sphere; the centroid moves to the bead.
TEST(FitSpheres, TrimsANeighboursPieceOffARegion) {
    const Dims d{50, 28, 28};
    auto L = ball_labels(d, 16, 14, 14, 9, 1);
    const auto B = ball_labels(d, 33.5, 14, 14, 9, 2);
    for (std::size_t p = 0; p < L.size(); ++p)
        if (B.data()[p] && !L.data()[p]) L.data()[p] = 2;
    for (std::size_t k = 0; k < d.nz; ++k)  // the bad cut: B's voxels up to x = 31.5 went to region 1
        for (std::size_t j = 0; j < d.ny; ++j)
            for (std::size_t i = 0; i < 31; ++i)
                if (L(i, j, k) == 2) L(i, j, k) = 1;
    const auto dist = distance_of(L);
    SphereFitOptions o;
    o.h_um = 40;
    o.under_volume_ratio = 1.2;  // region 1 holds ~1.35 beads
    o.reference_volume_um3 = 4.0 / 3.0 * std::numbers::pi * 729;
    const auto before = region_statistics(L, dist);
    ASSERT_EQ(before.size(), 2u);
    const double untrimmed_error = std::abs(before[0].centroid_um[0] - 16.0);
    const auto r = fit_spheres(L, dist, o);
    EXPECT_EQ(r.report.trimmed, 1u);
    const Bead* a = nullptr;
    for (const Bead& b : r.beads)
        if (std::abs(b.centre_um[0] - 16) < 5) a = &b;
    ASSERT_NE(a, nullptr);
    EXPECT_GT(untrimmed_error, 2.5);
    EXPECT_LT(std::abs(a->centre_um[0] - 16.0), 0.6 * untrimmed_error);
}

}  // namespace
}  // namespace tomodem

namespace tomodem {
namespace {

TEST(DropOverlappingBeads, RemovesTheSmallerOfAnInterpenetratingPairOnly) {
    BeadList b;
    b.push_back(Bead{1, {0, 0, 0}, 10.0});
    b.push_back(Bead{2, {12, 0, 0}, 7.0});   // overlaps bead 1 by 5 > 0.25 x 7: a flagged fragment
    b.back().status = BeadStatus::Flagged;
    b.push_back(Bead{5, {0, 0, 40}, 10.0});
    b.push_back(Bead{6, {0, 0, 53}, 7.0});   // overlaps by 4 = 0.57 x 7, unflagged: only beyond 0.5
    b.push_back(Bead{7, {0, 0, 26}, 7.0});   // overlaps bead 5 by 3 = 0.43 x 7, unflagged: pressed, stays
    b.push_back(Bead{3, {0, 19.5, 0}, 10.0});  // overlaps bead 1 by 0.5: touching neighbours stay
    b.push_back(Bead{4, {40, 0, 0}, 9.0});
    EXPECT_EQ(drop_overlapping_beads(b, 0.25), 2u);
    ASSERT_EQ(b.size(), 5u);
    // Order kept: 1, (2), 5, (6), 7, 3, 4.
    EXPECT_EQ(b[0].id, 1);
    EXPECT_EQ(b[1].id, 5);
    EXPECT_EQ(b[2].id, 7);
    EXPECT_EQ(b[3].id, 3);
    EXPECT_EQ(b[4].id, 4);
    BeadList none;
    EXPECT_EQ(drop_overlapping_beads(none), 0u);
}

// With the list's refinement report, its per-bead levels follow the beads
// (segment drops before the recovery of missed beads, whose held beads are
// read from the report by position).
TEST(DropOverlappingBeads, KeepsTheRefinementLevelsInStep) {
    BeadList b{Bead{1, {0, 0, 0}, 10.0}, Bead{2, {12, 0, 0}, 7.0}, Bead{3, {40, 0, 0}, 9.0}};
    RefineReport r;
    r.interior_level = {161, 162, 163};
    r.exterior_level = {145, 146, 147};
    r.blur_um = {20, 21, 22};
    r.fringe_gray = {1, 2, 3};
    EXPECT_EQ(drop_overlapping_beads(b, 0.25, &r), 1u);
    ASSERT_EQ(b.size(), 2u);
    EXPECT_EQ(r.interior_level, (std::vector<double>{161, 163}));
    EXPECT_EQ(r.exterior_level, (std::vector<double>{145, 147}));
    EXPECT_EQ(r.blur_um, (std::vector<double>{20, 22}));
    EXPECT_EQ(r.fringe_gray, (std::vector<double>{1, 3}));
    // A report of another list is left as it is.
    RefineReport other;
    other.interior_level = {1, 2, 3, 4};
    BeadList c{Bead{1, {0, 0, 0}, 10.0}, Bead{2, {12, 0, 0}, 7.0}};
    EXPECT_EQ(drop_overlapping_beads(c, 0.25, &other), 1u);
    EXPECT_EQ(other.interior_level.size(), 4u);
}

}  // namespace
}  // namespace tomodem
