// Watershed by flooding from h-maxima: touching balls split, plateaus and
// shallow necks do not, labels are 32-bit and deterministic.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "tomodem/distance.hpp"
#include "tomodem/watershed.hpp"

namespace tomodem {
namespace {

struct Ball { double x, y, z, r; };

Volume<uint8_t> balls(Dims d, const std::vector<Ball>& bs) {
    Volume<uint8_t> b(d, Spacing{2, 2, 2}, 0);  // 2 um voxels: distances in um
    for (std::size_t k = 0; k < d.nz; ++k)
        for (std::size_t j = 0; j < d.ny; ++j)
            for (std::size_t i = 0; i < d.nx; ++i)
                for (const Ball& s : bs)
                    if (std::hypot(i + 0.5 - s.x, j + 0.5 - s.y, k + 0.5 - s.z) <= s.r) b(i, j, k) = 255;
    return b;
}

TEST(Watershed, TwoTouchingBallsGiveTwoRegionsCoveringTheGlass) {
    const auto b = balls(Dims{40, 24, 24}, {{11, 12, 12, 8}, {27, 12, 12, 8.5}});
    const auto d = distance_map(b);
    const auto w = watershed(d, {.h_um = 2 * 2.0});
    EXPECT_EQ(w.count, 2u);
    EXPECT_NE(w.labels(11, 12, 12), w.labels(27, 12, 12));
    for (std::size_t p = 0; p < b.size(); ++p) EXPECT_EQ(b.data()[p] != 0, w.labels.data()[p] != 0);
    // The cut lies at the contact plane, x ~ 19: at most one voxel off.
    for (std::size_t i = 0; i < 40; ++i) {
        if (!b(i, 12, 12)) continue;
        const bool left = w.labels(i, 12, 12) == w.labels(11, 12, 12);
        if (i < 18) EXPECT_TRUE(left) << i;
        if (i > 20) EXPECT_FALSE(left) << i;
    }
}

TEST(Watershed, WideContactSplitsWithSmallHButShallowNeckDoesNot) {
    // Centres 12 voxels apart, radius 8: the neck radius is 5.3 voxels, so
    // the neck lies 2.7 voxels (5.4 um) below both peaks.
    const auto b = balls(Dims{40, 24, 24}, {{14, 12, 12, 8}, {26, 12, 12, 8}});
    const auto d = distance_map(b);
    EXPECT_EQ(watershed(d, {.h_um = 3.0}).count, 2u);
    EXPECT_EQ(watershed(d, {.h_um = 8.0}).count, 1u);
}

TEST(Watershed, PlateauTiesNeverSplitEvenWithZeroH) {
    // A box: its distance map has a flat ridge of equal maxima (ties).
    Volume<uint8_t> b(Dims{30, 12, 12}, Spacing{1, 1, 1}, 0);
    for (std::size_t k = 1; k < 11; ++k)
        for (std::size_t j = 1; j < 11; ++j)
            for (std::size_t i = 1; i < 29; ++i) b(i, j, k) = 255;
    const auto d = distance_map(b);
    EXPECT_EQ(watershed(d, {.h_um = 0.0}).count, 1u);
    EXPECT_EQ(watershed(d, {.h_um = 1.0}).count, 1u);
}

TEST(Watershed, LabelsFollowRasterOrderAndRepeatExactly) {
    const auto b = balls(Dims{40, 40, 20}, {{30, 10, 10, 6}, {10, 30, 10, 6}, {30, 30, 10, 6}});
    const auto d = distance_map(b);
    const auto w1 = watershed(d, {.h_um = 2.0});
    const auto w2 = watershed(d, {.h_um = 2.0});
    EXPECT_EQ(w1.count, 3u);
    EXPECT_EQ(w1.labels.values(), w2.labels.values());
    EXPECT_EQ(w1.labels(30, 10, 10), 1u);  // the first in raster order (slice, row, column)
    EXPECT_EQ(w1.labels(10, 30, 10), 2u);
    EXPECT_EQ(w1.labels(30, 30, 10), 3u);
}

TEST(Watershed, MoreThan65535RegionsKeepDistinct32BitLabels) {
    Volume<uint8_t> b(Dims{120, 120, 40}, Spacing{1, 1, 1}, 0);
    for (std::size_t k = 0; k < 40; k += 2)
        for (std::size_t j = 0; j < 120; j += 2)
            for (std::size_t i = 0; i < 120; i += 2) b(i, j, k) = 255;
    const auto w = watershed(distance_map(b), {.h_um = 0.5});
    EXPECT_EQ(w.count, 72000u);
    EXPECT_EQ(w.labels(118, 118, 38), 72000u);
}

TEST(Watershed, RejectsInfiniteDistancesAndNegativeH) {
    Volume<uint8_t> all(Dims{4, 4, 4}, Spacing{}, 255);
    EXPECT_THROW(watershed(distance_map(all)), InvalidInput);
    Volume<float> d(Dims{4, 4, 4}, Spacing{}, 1.0f);
    EXPECT_THROW(watershed(d, {.h_um = -1.0}), InvalidInput);
}

TEST(Watershed, EmptyImageHasNoRegion) {
    Volume<float> d(Dims{5, 5, 5}, Spacing{}, 0.0f);
    EXPECT_EQ(watershed(d).count, 0u);
}

}  // namespace
}  // namespace tomodem
