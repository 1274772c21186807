// The container estimate from the tomograph's bright wall: a synthetic
// calibrated stack of a tilted cylinder wall, a bottom plate with a hole, and
// beads touching the wall, with partial-volume edges and noise.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include "packing.hpp"
#include "tomodem/container_fit.hpp"
#include "tomodem/error.hpp"
#include "tomodem/volume.hpp"

namespace tomodem {
namespace {

using Eigen::Vector3d;

struct WallScene {
    double voxel = 4.0;
    std::size_t nx = 96, ny = 92, nz = 60;
    Vector3d axis_point{190.0, 183.0, 0.0};  // um, at z = 0
    Vector3d axis = test::tilted(1.4, 120);
    double radius = 150.0, thickness = 24.0;  // um
    std::size_t plate_slices = 6;             // bottom plate, with a hole
    double hole_radius = 36.0;
    double bead_radius = 30.0;
};

// Intensity with a one-voxel linear partial-volume ramp: 30 outside, 200 inside.
std::string write_scene(const WallScene& s, const std::string& name, double noise_sd) {
    Volume<std::uint8_t> v({s.nx, s.ny, s.nz}, {s.voxel, s.voxel, s.voxel});
    std::mt19937_64 rng(11);
    std::normal_distribution<double> noise(0.0, noise_sd);
    Vector3d e1, e2;
    test::perp_frame(s.axis, e1, e2);
    std::vector<Vector3d> beads;
    for (int b = 0; b < 6; ++b) {  // beads touching the wall at several heights
        const double a = b * 1.1, t = 60.0 + b * 30.0;
        beads.push_back(s.axis_point + t * s.axis + (s.radius - s.bead_radius) * (std::cos(a) * e1 + std::sin(a) * e2));
    }
    beads.push_back(s.axis_point + 120.0 * s.axis);  // one in the middle
    for (std::size_t k = 0; k < s.nz; ++k) {
        for (std::size_t j = 0; j < s.ny; ++j) {
            for (std::size_t i = 0; i < s.nx; ++i) {
                const Vector3d x(v.x_um(double(i)), v.y_um(double(j)), v.z_um(double(k)));
                const Vector3d w = x - s.axis_point;
                const double rho = (w - w.dot(s.axis) * s.axis).norm();
                double sd = std::min(rho - s.radius, s.radius + s.thickness - rho);  // inside wall > 0
                if (k < s.plate_slices) sd = std::max(sd, std::min(rho - s.hole_radius, s.radius + s.thickness - rho));
                for (const auto& c : beads) sd = std::max(sd, s.bead_radius - (x - c).norm());
                const double f = std::clamp(0.5 + sd / s.voxel, 0.0, 1.0);
                v(i, j, k) = std::uint8_t(std::clamp(std::lround(30 + 170 * f + noise(rng)), 0L, 255L));
            }
        }
    }
    const std::string path = std::string(TOMODEM_BINARY_DIR) + "/" + name;
    write_tiff(path, v);
    return path;
}

TEST(WallImage, InnerSurfaceOfATiltedWallGivesItsAxisAndRadius) {
    const WallScene s;
    const std::string path = write_scene(s, "test_container_wall.tif", 4.0);
    WallPointOptions o;
    const WallPoints wall = find_wall_points(path, o);
    EXPECT_GT(wall.threshold, 60.0);
    EXPECT_LT(wall.threshold, 170.0);
    // The plate slices are dropped, the others kept.
    EXPECT_LE(wall.slices_used, s.nz - s.plate_slices + 1);
    EXPECT_GE(wall.slices_used, s.nz - s.plate_slices - 2);
    for (std::size_t k : wall.slice_of_point) EXPECT_GE(k, s.plate_slices - 1);
    const CylinderFit f = fit_cylinder_to_wall(wall);
    std::printf("[ measured ] image wall fit: radius error %.3f um, axis error %.4f deg, %d points, threshold %.1f\n",
                f.radius_um - s.radius, angle_between_deg(f.axis_dir, test::av(s.axis)), f.n_used, wall.threshold);
    EXPECT_NEAR(f.radius_um, s.radius, 0.25 * s.voxel);
    EXPECT_LT(angle_between_deg(f.axis_dir, test::av(s.axis)), 0.15);
    EXPECT_LT(axis_offset_um(f.axis_point_um, f.axis_dir, test::av(s.axis_point), test::av(s.axis), f.axis_point_um),
              0.25 * s.voxel);
    EXPECT_FALSE(f.ill_conditioned) << f.warning;
    // The rays that hit a bead merged with the wall are rejected as outliers.
    EXPECT_LT(f.n_used, int(wall.points_um.size()));
}

TEST(WallImage, MidLevelThresholdOnANoiselessRampIsSubVoxelExact) {
    const WallScene s;
    const std::string path = write_scene(s, "test_container_wall_clean.tif", 0.0);
    WallPointOptions o;
    o.threshold = 115.0;  // the ramp's midpoint: the surface itself
    const CylinderFit f = fit_cylinder_to_wall(find_wall_points(path, o));
    EXPECT_NEAR(f.radius_um, s.radius, 0.06 * s.voxel);
    EXPECT_LT(angle_between_deg(f.axis_dir, test::av(s.axis)), 0.05);
}

TEST(WallImage, AnImageWithoutAWallIsAClearError) {
    // Constant: nothing to threshold.
    Volume<std::uint8_t> flat({40, 40, 5}, {4, 4, 4}, 30);
    const std::string p1 = std::string(TOMODEM_BINARY_DIR) + "/test_container_flat.tif";
    write_tiff(p1, flat);
    EXPECT_THROW(find_wall_points(p1), InvalidInput);
    // A bright disc around the centre and no wall: no ray finds an inner surface.
    Volume<std::uint8_t> disc({40, 40, 5}, {4, 4, 4}, 30);
    for (std::size_t k = 0; k < 5; ++k)
        for (std::size_t j = 0; j < 40; ++j)
            for (std::size_t i = 0; i < 40; ++i)
                if (std::hypot(double(i) - 19.5, double(j) - 19.5) < 10) disc(i, j, k) = 200;
    const std::string p2 = std::string(TOMODEM_BINARY_DIR) + "/test_container_disc.tif";
    write_tiff(p2, disc);
    EXPECT_THROW(find_wall_points(p2), InvalidInput);
    EXPECT_THROW(find_wall_points(std::string(TOMODEM_BINARY_DIR) + "/no_such_file.tif"), Error);
}

}  // namespace
}  // namespace tomodem
