// The files of `tomodem phantom`: the tiny preset end to end in seconds, the
// same seed giving the same bytes for one or two threads and any slab split.
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "phantom/random.hpp"
#include "tomodem/io.hpp"
#include "tomodem/phantom.hpp"
#include "tomodem/volume.hpp"

namespace tomodem {
namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

fs::path fresh_dir(const std::string& name) {
    const fs::path d = fs::path(TOMODEM_BINARY_DIR) / "test_out" / "phantom" / name;
    fs::remove_all(d);
    return d;
}

TEST(PhantomFiles, TinyPresetWritesTomogramTruthContainerAndParams) {
    const auto dir = fresh_dir("tiny");
    auto spec = phantom_preset("tiny");
    spec.seed = 5;
    write_phantom(spec, dir.string(), false);
    for (const char* f : {"tomogram.tif", "truth.csv", "container.json", "params.json"})
        EXPECT_TRUE(fs::exists(dir / f)) << f;
    const auto info = read_tiff_info((dir / "tomogram.tif").string());
    EXPECT_EQ(info.type, VoxelType::U8);
    EXPECT_EQ(info.dims.nx, 54u);
    EXPECT_DOUBLE_EQ(info.spacing.x, 50.0);
    const auto truth = read_beads_csv((dir / "truth.csv").string());
    ASSERT_EQ(truth.size(), 40u);
    int ellipsoids = 0;
    for (const auto& b : truth) ellipsoids += b.shape == "ellipsoid";
    EXPECT_EQ(ellipsoids, 2);
    const auto c = read_container_json((dir / "container.json").string());
    EXPECT_DOUBLE_EQ(c.radius_um, 1100.0);
    EXPECT_DOUBLE_EQ(c.hole_radius_um, 375.0);
    const auto params = nlohmann::json::parse(slurp(dir / "params.json"));
    EXPECT_EQ(params.at("seed").get<int>(), 5);
    EXPECT_EQ(params.at("preset").get<std::string>(), "tiny");
    EXPECT_DOUBLE_EQ(params.at("parameters").at("noise_sigma_gray").get<double>(), 14.0);
    EXPECT_EQ(params.at("aspherical").size(), 2u);
    EXPECT_LE(params.at("max_pair_overlap_um").get<double>(), spec.packing.overlap_tol_um);
    // The streamed stack is the in-memory rendering, byte for byte.
    const auto img = read_tiff_as<std::uint8_t>((dir / "tomogram.tif").string());
    const auto scene = build_phantom_scene(spec);
    const auto mem = render_volume(scene, spec.render, phantom_detail::hash2(spec.seed, 1));
    EXPECT_EQ(img.dims(), mem.dims());
    EXPECT_EQ(img.values(), mem.values());
    // The truth file is the scene's truth.
    for (std::size_t i = 0; i < truth.size(); ++i) {
        EXPECT_EQ(truth[i].id, scene.beads[i].bead.id);
        for (int a = 0; a < 3; ++a) EXPECT_NEAR(truth[i].centre_um[a], scene.beads[i].bead.centre_um[a], 1e-9);
    }
}

TEST(PhantomFiles, AfterOpeningKeepsIdsAndRemovesDischargedBeads) {
    const auto dir = fresh_dir("after");
    auto spec = phantom_preset("tiny");
    spec.seed = 3;
    write_phantom(spec, dir.string(), true);
    ASSERT_TRUE(fs::exists(dir / "tomogram_after.tif"));
    const auto before = read_beads_csv((dir / "truth.csv").string());
    const auto after = read_beads_csv((dir / "truth_after.csv").string());
    ASSERT_FALSE(after.empty());
    EXPECT_LE(after.size(), before.size());
    std::map<std::int64_t, Bead> by_id;
    for (const auto& b : before) by_id[b.id] = b;
    double moved = 0;
    const auto c = read_container_json((dir / "container.json").string());
    for (const auto& b : after) {
        ASSERT_TRUE(by_id.count(b.id)) << "id " << b.id;
        EXPECT_DOUBLE_EQ(b.radius_um, by_id[b.id].radius_um);
        EXPECT_EQ(b.shape, by_id[b.id].shape);
        double d2 = 0;
        for (int a = 0; a < 3; ++a) d2 += std::pow(b.centre_um[a] - by_id[b.id].centre_um[a], 2);
        moved = std::max(moved, std::sqrt(d2));
        // Nothing left that is below the shutter.
        EXPECT_GT(b.centre_um[2], (*c.hole_center_um)[2] - c.hole_depth_um - 1.0);
    }
    EXPECT_GT(moved, 1.0);  // the DEM did run
    EXPECT_EQ(read_tiff_info((dir / "tomogram_after.tif").string()).dims,
              read_tiff_info((dir / "tomogram.tif").string()).dims);
}

TEST(PhantomFiles, SameSeedSameBytesForOneAndTwoThreadsAndAnySlab) {
    const auto spec = phantom_preset("tiny");
    const auto scene = build_phantom_scene(spec);
    omp_set_num_threads(1);
    const auto one = render_volume(scene, spec.render, 11);
    omp_set_num_threads(2);
    const auto two = render_volume(scene, spec.render, 11);
    EXPECT_EQ(one.values(), two.values());
    // Slab by slab, odd slab sizes, as the TIFF writer streams it.
    std::vector<std::uint8_t> slabs(scene.dims.count());
    for (std::size_t k0 = 0; k0 < scene.dims.nz; k0 += 7) {
        const std::size_t n = std::min<std::size_t>(7, scene.dims.nz - k0);
        render_slab(scene, spec.render, 11, k0, n, slabs.data() + k0 * scene.dims.slice());
    }
    EXPECT_EQ(one.values(), slabs);
    const auto other = render_volume(scene, spec.render, 12);
    EXPECT_NE(one.values(), other.values());

    const auto d1 = fresh_dir("det1"), d2 = fresh_dir("det2");
    omp_set_num_threads(1);
    write_phantom(spec, d1.string(), false);
    omp_set_num_threads(2);
    write_phantom(spec, d2.string(), false);
    for (const char* f : {"tomogram.tif", "truth.csv", "container.json", "params.json"})
        EXPECT_EQ(slurp(d1 / f), slurp(d2 / f)) << f;
}

TEST(PhantomFiles, ArtifactsAreWhereTheyShouldBe) {
    // A tiny scene with all artifacts: the wall is bright, the plate is
    // bright, the air above the packing is at void gray plus drift.
    auto spec = phantom_preset("tiny");
    spec.render.noise_sigma_gray = 0;
    spec.render.ring_count = 0;
    spec.render.splash_per_mm3 = 0;
    spec.render.drift_gray_per_mm = 0;
    const auto sc = build_phantom_scene(spec);
    const auto img = render_volume(sc, spec.render, 1);
    const auto& c = sc.container;
    const auto& h = sc.spacing;
    // Voxel in the wall, on the x axis through the hole centre, mid height.
    const std::size_t k = sc.dims.nz - 2;
    const double cx = (*c.hole_center_um)[0], cy = (*c.hole_center_um)[1];
    const auto wall_i = static_cast<std::size_t>((cx + c.radius_um + 150.0) / h.x);
    const auto j = static_cast<std::size_t>(cy / h.y);
    EXPECT_NEAR(img(wall_i, j, k), spec.render.wall_gray, 2.0);
    // The air above the heap, on the axis.
    EXPECT_NEAR(img(static_cast<std::size_t>(cx / h.x), j, k), spec.render.void_gray, 1.0);
    // The plate, half a radius outside the hole, in the middle of its thickness.
    const double zp = (*c.hole_center_um)[2] - 0.5 * c.hole_depth_um;
    const auto plate_i = static_cast<std::size_t>((cx + 0.5 * (c.hole_radius_um + c.radius_um)) / h.x);
    EXPECT_NEAR(img(plate_i, j, static_cast<std::size_t>(zp / h.z)), spec.render.plate_gray, 2.0);
    // Rings and splashes change the image, each on its own.
    auto with_rings = spec.render;
    with_rings.ring_count = 20;
    with_rings.ring_gray = 10;
    EXPECT_NE(render_volume(sc, with_rings, 1).values(), img.values());
    auto with_splash = spec.render;
    with_splash.splash_per_mm3 = 2;
    const auto sp = render_volume(sc, with_splash, 1);
    int brighter = 0;
    for (std::size_t i = 0; i < sp.size(); ++i) brighter += sp.values()[i] > img.values()[i] + 10;
    EXPECT_GT(brighter, 0);
}

}  // namespace
}  // namespace tomodem
