// Packings poured into the hourglass container: no overlaps beyond the
// tolerance, the paper's density, the hole tube filled, deterministic.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "tomodem/error.hpp"
#include "tomodem/phantom.hpp"

namespace tomodem {
namespace {

double height_above_plate(const Container& c, const Vec3& p) {
    const Vec3 h = *c.hole_center_um;
    return (p[0] - h[0]) * c.bottom_normal[0] + (p[1] - h[1]) * c.bottom_normal[1] + (p[2] - h[2]) * c.bottom_normal[2];
}

TEST(PhantomPacking, TinyPresetHasNoOverlapBeyondToleranceAndEveryBeadInside) {
    const auto spec = phantom_preset("tiny");
    const auto sc = build_phantom_scene(spec);
    ASSERT_EQ(sc.beads.size(), 40u);
    const auto ov = measure_overlaps(sc.beads, sc.container);
    EXPECT_LE(ov.max_pair_um, spec.packing.overlap_tol_um) << "beads " << ov.worst_pair_a << ", " << ov.worst_pair_b;
    EXPECT_LE(ov.max_wall_um, spec.packing.overlap_tol_um) << "bead " << ov.worst_wall_id;
    // The packing is in contact: some pair nearly touches (within 1 um).
    EXPECT_GT(ov.max_pair_um, -1.0);
    std::set<std::int64_t> ids;
    for (const auto& b : sc.beads) {
        ids.insert(b.bead.id);
        EXPECT_GE(b.bead.radius_um, spec.packing.radius.min_um);
        EXPECT_LE(b.bead.radius_um, spec.packing.radius.max_um);
        EXPECT_GE(height_above_plate(sc.container, b.bead.centre_um), -spec.container.hole_depth_um);
    }
    EXPECT_EQ(ids.size(), 40u);
    EXPECT_EQ(*ids.begin(), 1);
}

TEST(PhantomPacking, SmallPresetPacksInThePapersRangeAndFillsTheHoleTube) {
    const auto spec = phantom_preset("small");
    const auto sc = build_phantom_scene(spec);
    const auto ov = measure_overlaps(sc.beads, sc.container);
    EXPECT_LE(ov.max_pair_um, spec.packing.overlap_tol_um);
    EXPECT_LE(ov.max_wall_um, spec.packing.overlap_tol_um);
    const double rm = spec.packing.radius.mean_um;
    double top = 0;
    int in_tube = 0;
    for (const auto& b : sc.beads) {
        const double h = height_above_plate(sc.container, b.bead.centre_um);
        top = std::max(top, h);
        if (h < 0) ++in_tube;
    }
    // Bulk: two radii from the wall and the plate, three below the heap top.
    const double phi = packing_fraction(phantom_truth(sc), sc.container, 2 * rm, 2 * rm, top - 3 * rm);
    EXPECT_GE(phi, 0.58);
    EXPECT_LE(phi, 0.64);
    EXPECT_GE(in_tube, 2);  // beads fill the hole tube down to the shutter
}

TEST(PhantomPacking, SameSeedSameBeadsOtherSeedOtherBeads) {
    const auto spec = phantom_preset("tiny");
    const auto a = build_phantom_scene(spec).beads;
    const auto b = build_phantom_scene(spec).beads;
    auto other = spec;
    other.seed = 2;
    const auto c = build_phantom_scene(other).beads;
    ASSERT_EQ(a.size(), b.size());
    double diff = 0;
    for (std::size_t i = 0; i < a.size(); ++i) {
        EXPECT_EQ(a[i].bead.centre_um, b[i].bead.centre_um);
        EXPECT_EQ(a[i].bead.radius_um, b[i].bead.radius_um);
        diff += std::abs(a[i].bead.centre_um[0] - c[i].bead.centre_um[0]);
    }
    EXPECT_GT(diff, 100.0);
}

TEST(PhantomPacking, EllipsoidsAndBubblesHaveConsistentTruth) {
    auto spec = phantom_preset("tiny");
    spec.packing.aspherical_count = 4;
    spec.packing.bubble_fraction = 0.5;
    const auto sc = build_phantom_scene(spec);
    int ellipsoids = 0, bubbles = 0;
    for (const auto& b : sc.beads) {
        const auto& a = b.semi_axes_um;
        if (b.bead.shape == "ellipsoid") {
            ++ellipsoids;
            // Volume-equivalent radius and a bounding sphere that holds it.
            EXPECT_NEAR(std::cbrt(a[0] * a[1] * a[2]), b.bead.radius_um, 1e-9 * b.bead.radius_um);
            EXPECT_DOUBLE_EQ(b.collision_radius_um, std::max({a[0], a[1], a[2]}));
            const double q = a[0] / std::min(a[1], a[2]);
            EXPECT_GE(q, spec.packing.aspect_min - 1e-12);
            EXPECT_LE(q, spec.packing.aspect_max + 1e-12);
            // Rotation is orthonormal.
            const auto& m = b.rotation;
            for (int i = 0; i < 3; ++i)
                for (int j = 0; j < 3; ++j) {
                    double s = 0;
                    for (int k = 0; k < 3; ++k) s += m[3 * k + i] * m[3 * k + j];
                    EXPECT_NEAR(s, i == j ? 1.0 : 0.0, 1e-12);
                }
            EXPECT_EQ(b.bubble_radius_um, 0.0);
        } else {
            EXPECT_EQ(b.bead.shape, "sphere");
        }
        if (b.bubble_radius_um > 0) {
            ++bubbles;
            const Vec3 d = {b.bubble_centre_um[0] - b.bead.centre_um[0], b.bubble_centre_um[1] - b.bead.centre_um[1],
                            b.bubble_centre_um[2] - b.bead.centre_um[2]};
            const double off = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
            // Wholly inside the glass, 10 % of the radius from its surface.
            EXPECT_LE(off + b.bubble_radius_um, 0.9 * b.bead.radius_um + 1e-9);
            EXPECT_GE(b.bubble_radius_um, spec.packing.bubble_radius_min_rel * b.bead.radius_um - 1e-9);
            EXPECT_LE(b.bubble_radius_um, spec.packing.bubble_radius_max_rel * b.bead.radius_um + 1e-9);
        }
    }
    EXPECT_EQ(ellipsoids, 4);
    EXPECT_GE(bubbles, 8);  // half of 36 spheres, drawn
    EXPECT_LE(bubbles, 28);
}

TEST(PhantomPacking, SetTwoRadiiStayInTheSievedRange) {
    auto spec = phantom_preset("3b_1");
    EXPECT_EQ(spec.packing.n_beads, 1950);
    EXPECT_DOUBLE_EQ(spec.container.hole_radius_um, 750.0);
    spec.packing.n_beads = 60;
    spec.packing.relax_iterations = 200;
    const auto sc = build_phantom_scene(spec);
    for (const auto& b : sc.beads) {
        EXPECT_GE(b.bead.radius_um, 200.0);
        EXPECT_LE(b.bead.radius_um, 250.0);
    }
}

TEST(PhantomPacking, PaperPresetsFollowTableOneAndTwo) {
    const std::map<std::string, std::pair<int, double>> expect = {
        {"3_1", {1041, 750}}, {"3_2", {1045, 750}}, {"3_3", {1030, 750}}, {"4_5", {1105, 1000}},
        {"3b_1", {1950, 750}}, {"3b_3", {1889, 750}}, {"4b_1", {1911, 1000}}, {"4b_2", {1950, 1000}},
        {"4b_3", {1899, 1000}}};
    for (const auto& [name, e] : expect) {
        const auto s = phantom_preset(name);
        EXPECT_EQ(s.packing.n_beads, e.first) << name;
        EXPECT_DOUBLE_EQ(s.container.hole_radius_um, e.second) << name;
        EXPECT_DOUBLE_EQ(s.container.radius_um, 3000.0) << name;
        EXPECT_DOUBLE_EQ(s.container.hole_depth_um, 1000.0) << name;
        EXPECT_DOUBLE_EQ(s.voxel_um.x, 4.0) << name;
        EXPECT_GE(s.container.axis_tilt_deg, 0.1) << name;
        EXPECT_LE(s.container.axis_tilt_deg, 1.4) << name;
        EXPECT_EQ(std::lround(s.field_um / s.voxel_um.x), 1599) << name;
    }
    EXPECT_THROW(phantom_preset("5_1"), InvalidInput);
    EXPECT_THROW(phantom_preset("tiny", -1.0), InvalidInput);
    // Any preset at a chosen voxel size: the physics stays, the grid changes.
    const auto coarse = phantom_preset("4_5", 8.0);
    EXPECT_DOUBLE_EQ(coarse.voxel_um.z, 8.0);
    EXPECT_DOUBLE_EQ(coarse.render.psf_sigma_um, 8.0);
    EXPECT_EQ(coarse.packing.n_beads, 1105);
}

TEST(PhantomPacking, BadParametersAreRefusedByName) {
    auto spec = phantom_preset("tiny");
    spec.container.hole_radius_um = 5000;
    try {
        build_phantom_scene(spec);
        FAIL() << "no error";
    } catch (const InvalidInput& e) {
        EXPECT_NE(std::string(e.what()).find("hole_radius_um"), std::string::npos) << e.what();
    }
    spec = phantom_preset("tiny");
    spec.render.noise_sigma_gray = -1;
    EXPECT_THROW(validate_phantom_spec(spec), InvalidInput);
    spec = phantom_preset("tiny");
    spec.packing.n_beads = 0;
    EXPECT_THROW(validate_phantom_spec(spec), InvalidInput);
}

}  // namespace
}  // namespace tomodem
