// drop_splashes (tomodem/spheres.hpp): a region far smaller than the list's
// beads whose refined edge is not a glass bead's goes, and any whose inside
// is brighter than glass by more than the contrast, and a fit without a glass
// edge centred on a splash blob; small glass beads, bead-sized beads with a
// splash on them and poorly fitted beads away from splashes stay.
#include <gtest/gtest.h>

#include <cmath>
#include <initializer_list>
#include <limits>

#include "tomodem/preprocess.hpp"
#include "tomodem/spheres.hpp"

namespace tomodem {
namespace {

constexpr double kGlass = 160.0, kVoid = 145.0, kNaN = std::numeric_limits<double>::quiet_NaN();

struct Listed {
    BeadList beads;
    RefineReport refined;
    void add(std::int64_t id, double r, double interior, double fringe = 62.0, double blur_um = 25.0) {
        Bead b;
        b.id = id;
        b.radius_um = r;
        b.centre_um = {double(id) * 1000.0, 0.0, 0.0};
        beads.push_back(b);
        refined.interior_level.push_back(interior);
        refined.exterior_level.push_back(kVoid);
        refined.fringe_gray.push_back(std::isfinite(interior) ? fringe : kNaN);
        refined.blur_um.push_back(std::isfinite(interior) ? blur_um : kNaN);
    }
};

bool has(const BeadList& beads, std::int64_t id) {
    for (const Bead& b : beads)
        if (b.id == id) return true;
    return false;
}

// The beads of ids kept are in the list, those of ids dropped are not.
void expect_fates(const BeadList& beads, std::initializer_list<std::int64_t> kept,
                  std::initializer_list<std::int64_t> dropped) {
    for (std::int64_t id : kept) EXPECT_TRUE(has(beads, id)) << "bead " << id << " should stay";
    for (std::int64_t id : dropped) EXPECT_FALSE(has(beads, id)) << "bead " << id << " should go";
}

TEST(SplashFilter, DropsSmallRegionsWithoutAGlassEdgeOnly) {
    Listed l;
    for (int k = 0; k < 100; ++k) l.add(k + 1, 275.0 + 27.0 * std::sin(0.7 * k), kGlass + 0.5 * std::cos(k));
    l.add(201, 120.0, kNaN);           // small, refinement found no edge: noise or debris
    l.add(202, 130.0, kGlass + 20.0);  // small and brighter than glass: a splash
    l.add(203, 125.0, kGlass + 1.0);   // small glass bead: stays
    l.add(204, 280.0, kGlass + 14.0);  // bead-sized with a splash on it (0.93 of the contrast): stays
    l.add(205, 270.0, kNaN);           // bead-sized whose refinement failed: stays
    l.add(206, 280.0, kGlass + 20.0);  // bead-sized, brighter than glass by more than the contrast: the plate's glass
    const std::size_t dropped = drop_splashes(l.beads, l.refined, kGlass, kVoid);
    EXPECT_EQ(dropped, 3u);
    expect_fates(l.beads, {203, 204, 205}, {201, 202, 206});
    EXPECT_EQ(l.beads.size(), 103u);
}

TEST(SplashFilter, LeavesShortListsAndMissingLevelsAlone) {
    Listed l;
    for (int k = 0; k < 5; ++k) l.add(k + 1, 275.0, kGlass);
    l.add(6, 50.0, kNaN);
    EXPECT_EQ(drop_splashes(l.beads, l.refined, kGlass, kVoid), 0u);  // too few beads for a distribution
    Listed m;
    for (int k = 0; k < 50; ++k) m.add(k + 1, 275.0 + k % 7, kGlass);
    m.add(99, 50.0, kNaN);
    RefineReport none;  // not refined: no levels
    EXPECT_EQ(drop_splashes(m.beads, none, kGlass, kVoid), 0u);
    EXPECT_EQ(drop_splashes(m.beads, m.refined, kGlass, kGlass), 0u);  // no contrast: nothing to judge by
    EXPECT_EQ(drop_splashes(m.beads, m.refined, kGlass, kVoid), 1u);
}

SplashBlob blob_at(const Bead& b, double dx_um, double sigma_um = 80.0) {
    SplashBlob s;
    s.centre_um = {b.centre_um[0] + dx_um, b.centre_um[1], b.centre_um[2]};
    s.amplitude_gray = 45.0, s.sigma_um = sigma_um;
    return s;
}

// A splash in the air between beads, refined as a ball, has no glass/air
// fringe and sits on its splash's blob: it goes. A bead with a splash on it
// keeps its fringe; a poorly fitted bead without one lies far from any blob.
TEST(SplashFilter, DropsEdgelessFitsOnASplashBlob) {
    Listed l;
    for (int k = 0; k < 100; ++k) l.add(k + 1, 275.0 + 27.0 * std::sin(0.7 * k), kGlass, 62.0 + 2.0 * std::cos(k));
    l.add(301, 200.0, kGlass + 6.0, -9.0);  // no fringe, on a blob: the splash
    l.add(302, 190.0, kNaN);                // refinement failed, on a blob: the splash
    l.add(303, 280.0, kGlass + 8.0, 60.0);  // fringe, a blob on its edge: a bead under a splash
    l.add(304, 260.0, kGlass, -60.0);       // no fringe, no blob near: a bead fitted poorly stays
    l.add(305, 250.0, kGlass + 3.0, 20.0);  // a third of the fringe, on a blob: still an edge
    l.add(306, 190.0, kGlass + 1.0, -9.0);  // no fringe, 0.87 radii but 1.7 sigma off a wide blob: the splash
    l.add(307, 235.0, kGlass + 1.0, 6.0);   // little fringe, 0.95 radii and 7 sigma off a narrow blob: stays
    l.add(308, 214.0, kGlass + 1.0, 37.0, 130.0);  // a fringe, but blurred 5 times the beads' edge, on a blob: the splash
    l.add(309, 280.0, kGlass + 4.0, 50.0, 55.0);   // blurred twice the beads' edge, on a blob: a bead under a splash
    std::vector<SplashBlob> blobs = {blob_at(l.beads[100], 40.0), blob_at(l.beads[101], -20.0),
                                     blob_at(l.beads[102], 250.0), blob_at(l.beads[103], 500.0),
                                     blob_at(l.beads[104], 30.0), blob_at(l.beads[105], 165.0, 95.0),
                                     blob_at(l.beads[106], 223.0, 30.0), blob_at(l.beads[107], 31.0, 99.0),
                                     blob_at(l.beads[108], 60.0, 99.0)};
    Listed without = l;
    EXPECT_EQ(drop_splashes(without.beads, without.refined, kGlass, kVoid), 0u);  // no blobs: the rule is off
    EXPECT_EQ(drop_splashes(l.beads, l.refined, kGlass, kVoid, &blobs), 4u);
    expect_fates(l.beads, {303, 304, 305, 307, 309}, {301, 302, 306, 308});
}

TEST(SplashFilter, FringeRuleIsOffWhereNoFringeIsFitted) {
    Listed l;
    for (int k = 0; k < 100; ++k) l.add(k + 1, 275.0 + 27.0 * std::sin(0.7 * k), kGlass, 0.0);
    l.add(301, 200.0, kGlass + 6.0, 0.0);  // on a blob, but no bead has a fringe to compare with
    const std::vector<SplashBlob> blobs = {blob_at(l.beads.back(), 10.0)};
    EXPECT_EQ(drop_splashes(l.beads, l.refined, kGlass, kVoid, &blobs), 0u);
}

}  // namespace
}  // namespace tomodem
