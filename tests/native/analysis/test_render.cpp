#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "tomodem/error.hpp"
#include "tomodem/render.hpp"
#include "tomodem/volume.hpp"

using namespace tomodem;

namespace {
std::string tmp(const char* name) { return (std::filesystem::temp_directory_path() / name).string(); }
Bead bead(std::int64_t id, double x, double y, double z, double r) {
    Bead b;
    b.id = id;
    b.centre_um = {x, y, z};
    b.radius_um = r;
    return b;
}
const RenderGrid kGrid{{64, 60, 50}, {2.0, 2.0, 2.0}};
}  // namespace

TEST(Render, LabelsCarryTheIdAndTheSphereVolume) {
    const BeadList beads = {bead(42, 64, 60, 50, 20), bead(7, 20, 20, 20, 8)};
    const auto path = tmp("tomodem_render_labels.tif");
    render_beads(beads, kGrid, RenderKind::Labels, path);
    const auto v = read_tiff_as<std::uint16_t>(path);
    EXPECT_EQ(v.dims(), kGrid.dims);
    EXPECT_EQ(v.spacing(), kGrid.spacing);
    std::size_t n42 = 0, n7 = 0;
    for (auto x : v.values()) n42 += x == 42, n7 += x == 7;
    EXPECT_NEAR(n42 * 8.0 / (4.0 / 3 * M_PI * 8000), 1.0, 0.01);
    EXPECT_NEAR(n7 * 8.0 / (4.0 / 3 * M_PI * 512), 1.0, 0.05);
    EXPECT_EQ(v(32, 30, 25), 42);  // voxel centre (65, 61, 51) is inside
    std::filesystem::remove(path);
}

TEST(Render, LargeIdsGoToFloatLabelsAndHugeIdsAreRefused) {
    const auto path = tmp("tomodem_render_f32.tif");
    render_beads({bead(70000, 64, 60, 50, 10)}, kGrid, RenderKind::Labels, path);
    EXPECT_EQ(read_tiff_info(path).type, VoxelType::F32);
    EXPECT_THROW(render_beads({bead(20000000, 64, 60, 50, 10)}, kGrid, RenderKind::Labels, path), InvalidInput);
    std::filesystem::remove(path);
}

TEST(Render, DiscrepancyEstimatesRadiusAndPositionErrors) {
    const auto bin = tmp("tomodem_render_bin.tif");
    render_beads({bead(1, 64, 60, 50, 20)}, kGrid, RenderKind::Binary, bin);
    const auto same = sphere_discrepancy({bead(1, 64, 60, 50, 20)}, bin, "");
    EXPECT_EQ(same.beads[0].missing_voxels + same.beads[0].extra_voxels, 0u);
    // Radius 2 um (one voxel) too small: dr_est near 2 um (eq. 1).
    const auto small = sphere_discrepancy({bead(1, 64, 60, 50, 18)}, bin, "");
    EXPECT_NEAR(small.beads[0].dr_est_um, 2.0 * (18.0 * 18 + 18 * 20 + 20 * 20) / 3 / (18.0 * 18), 0.2);
    // Centre 2 um off: dx_est near 2 um (eq. 2, first order).
    const auto diff = tmp("tomodem_render_diff.tif");
    const auto moved = sphere_discrepancy({bead(1, 66, 60, 50, 20)}, bin, diff);
    EXPECT_NEAR(moved.beads[0].dx_est_um, 2.0, 0.3);
    EXPECT_GT(moved.beads[0].extra_voxels, 0u);
    EXPECT_GT(moved.beads[0].missing_voxels, 0u);
    const auto d = read_tiff_as<std::uint8_t>(diff);
    std::size_t marked = 0;
    for (auto x : d.values()) marked += x != 0;
    EXPECT_EQ(marked, moved.beads[0].missing_voxels + moved.beads[0].extra_voxels);
    std::filesystem::remove(bin);
    std::filesystem::remove(diff);
}

TEST(Render, DifferenceOfIdenticalListsIsEmptyAndOfMovedBeadsIsNot) {
    const auto out = tmp("tomodem_render_bd.tif"), png = tmp("tomodem_render_cut.png");
    const BeadList a = {bead(1, 40, 60, 40, 15), bead(2, 80, 60, 40, 15)};
    const auto same = beads_difference(a, a, kGrid, out, png, 60);
    EXPECT_EQ(same.only_first_voxels + same.only_second_voxels, 0u);
    EXPECT_GT(same.both_voxels, 0u);
    EXPECT_TRUE(std::filesystem::exists(png));
    BeadList b = a;
    b[1].centre_um[2] += 10;
    const auto moved = beads_difference(a, b, kGrid, out, "", 60);
    EXPECT_EQ(moved.only_first_voxels, moved.only_second_voxels);  // the same sphere shifted inside the grid
    EXPECT_GT(moved.only_first_voxels, 0u);
    std::filesystem::remove(out);
    std::filesystem::remove(png);
}
