// The detection's estimates on rendered phantoms, where the truth of the
// scene is known (this folder links every concern: the phantom renders, the
// preprocessing measures).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>

#include "tomodem/phantom.hpp"
#include "tomodem/preprocess.hpp"

namespace tomodem {
namespace {

// The `tiny` phantom's scene and its tomograph as floats.
struct TinyScan {
    PhantomScene scene;
    Volume<float> gray;
};
TinyScan tiny_scan() {
    const PhantomSpec spec = phantom_preset("tiny");
    TinyScan t{build_phantom_scene(spec), {}};
    const Volume<std::uint8_t> u8 = render_volume(t.scene, spec.render, spec.seed);
    t.gray = Volume<float>(u8.dims(), u8.spacing());
    std::copy(u8.values().begin(), u8.values().end(), t.gray.data());
    return t;
}

// The bottom plate's body: the slices whose inside is mostly the plate, and
// the hole in them, on the `tiny` phantom (50 um voxels; its plate spans z
// 150-650 um, the hole's radius 375 um). segment drops the fits centred in
// the body outside the hole (drop_beads_in_plate).
TEST(PlateBody, FoundWithItsHoleOnTheTinyPhantom) {
    const TinyScan t = tiny_scan();
    const PhantomScene& scene = t.scene;
    const Volume<float>& g = t.gray;
    const auto r = preprocess(g, {});
    ASSERT_TRUE(r.report.wall.found);
    const double vz = g.spacing().z, top = scene.container.bottom_point_um[2];
    const double bottom = top - scene.container.hole_depth_um;
    ASSERT_GE(r.report.plate_slice_end, r.report.plate_slice_begin + 4);
    EXPECT_GE(double(r.report.plate_slice_begin) * vz, bottom - vz);   // within the body
    EXPECT_LE(double(r.report.plate_slice_end) * vz, top + vz);
    EXPECT_GE(r.report.plate_hole_radius_um, scene.container.hole_radius_um);  // the whole hole
    EXPECT_LE(r.report.plate_hole_radius_um, scene.container.hole_radius_um + 3 * vz);  // the tube's blur, 2.5 voxels here
}

// The glass the bright exclusion took, kept for the recovery of beads under
// a splash, lies above the plate's body: the plate's glass and the hole
// tube's are no beads. The exclusion takes glass there (the plate's blurred
// top, beads at the wall), and none of it is glass the threshold missed.
TEST(PlateBody, BrightGlassLiesAboveIt) {
    PreprocessOptions o;
    o.keep_bright_glass = true;
    const auto r = preprocess(tiny_scan().gray, o);
    ASSERT_GT(r.report.plate_slice_end, r.report.plate_slice_begin);
    ASSERT_EQ(r.bright_glass.dims(), r.binary.dims());
    const std::size_t below = r.report.plate_slice_end * r.bright_glass.dims().slice();
    const auto& v = r.bright_glass.values();
    EXPECT_TRUE(std::all_of(v.begin(), v.begin() + std::ptrdiff_t(below), [](std::uint8_t x) { return x == 0; }));
    EXPECT_TRUE(std::any_of(v.begin() + std::ptrdiff_t(below), v.end(), [](std::uint8_t x) { return x != 0; }));
    for (std::size_t p = 0; p < v.size(); ++p)
        if (v[p]) ASSERT_EQ(r.binary.values()[p], 0) << "voxel " << p << " is in both";
}

}  // namespace
}  // namespace tomodem
