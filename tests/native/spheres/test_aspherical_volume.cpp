// The glass of an aspherical bead measured on the gray image
// (spheres/aspherical_volume.cpp): an ellipsoid of 22 voxels and aspect 1.25
// touching a sphere at its long tip, started from a sphere fit 7 % small and
// a voxel off, as the paper size's ellipsoids come out of the refinement.
// What is left noiseless is the neighbour's fringe at the contact (not
// modelled) and the overlap of the two partial volumes there.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "spheres/synthetic.hpp"
#include "tomodem/spheres.hpp"

namespace tomodem {
namespace {

using testing::render;
using testing::SynthBead;
using testing::SynthOptions;

struct Measured {
    double dr = 0, dc = 0;
};

Measured measure(double noise, bool cut_below) {
    SynthOptions o;
    o.nx = o.ny = o.nz = 96;
    o.noise = noise;
    o.fringe = 18;
    o.psf_sigma = 0.8;
    o.seed = 5;
    const double r = 22, q = 1.25;  // 20 voxels and more: the beads flag_aspherical_fits flags
    SynthBead e{44.3, 45.6, 46.2, r};
    e.ax = q, e.ay = e.az = 1.0 / std::sqrt(q);  // volume-equivalent radius r
    const SynthBead touching{e.x + r * q + 14.0 + 0.3, e.y, e.z, 14.0};
    Volume<float> g = render({e, touching}, o);
    Bead start;
    start.id = 1;
    start.centre_um = {e.x + 1.0, e.y - 0.5, e.z + 0.5};
    start.radius_um = 0.93 * r;
    BeadList nbrs(1);
    nbrs[0].id = 2;
    nbrs[0].centre_um = {touching.x, touching.y, touching.z};
    nbrs[0].radius_um = touching.r;
    const EdgeLevels edge{160.0, 145.0, 0.9};
    std::function<bool(double, double, double)> cut;
    if (cut_below) cut = [](double, double, double z) { return z < 20.0; };  // the bead reaches down to z = 26
    const GlassVolume v = glass_volume(g, {0, 0, 0}, start, edge, 1.35 * start.radius_um + 4 * 0.9, nbrs, {edge}, cut);
    Measured m;
    m.dr = v.radius_um - r;
    m.dc = std::hypot(v.centroid_um[0] - e.x, v.centroid_um[1] - e.y, v.centroid_um[2] - e.z);
    std::printf("ellipsoid (noise %.0f%s): radius %+.4f voxel, centroid %.4f voxel off; axes %.2f %.2f %.2f "
                "(true %.2f %.2f %.2f); levels %.2f / %.2f\n",
                noise, cut_below ? ", cut below" : "", m.dr, m.dc, v.semi_axes_um[0], v.semi_axes_um[1], v.semi_axes_um[2],
                r / std::sqrt(q), r / std::sqrt(q), r * q, v.interior, v.exterior);
    return m;
}

TEST(AsphericalVolume, NoiselessEllipsoidComesBackToItsVolumeAndCentroid) {
    const Measured m = measure(0.0, false);
    EXPECT_LT(std::abs(m.dr), 0.05);  // the sphere fit's: 1.5 voxels
    EXPECT_LT(m.dc, 0.15);
}

TEST(AsphericalVolume, NoisyEllipsoidAtThePapersNoise) {
    const Measured m = measure(14.0, false);
    EXPECT_LT(std::abs(m.dr), 0.2);
    EXPECT_LT(m.dc, 0.3);
}

TEST(AsphericalVolume, ACutAwayFromTheBeadChangesNothing) {
    const Measured a = measure(0.0, false), b = measure(0.0, true);
    EXPECT_NEAR(a.dr, b.dr, 0.01);
    EXPECT_NEAR(a.dc, b.dc, 0.01);
}

TEST(AsphericalVolume, ACutThroughTheBeadLeavesItUnmeasured) {
    SynthOptions o;
    o.noise = 0;
    const Volume<float> g = render({{24, 24, 24, 10}}, o);
    Bead b;
    b.centre_um = {24, 24, 24};
    b.radius_um = 10;
    const GlassVolume v = glass_volume(g, {0, 0, 0}, b, {160, 145, 0.7}, 15.0, {}, {},
                                       [](double, double, double z) { return z < 20.0; });
    EXPECT_EQ(v.volume_um3, 0.0);
}

TEST(AsphericalVolume, NoGlassGivesNoVolume) {
    Volume<float> g(Dims{20, 20, 20}, Spacing{1, 1, 1}, 145.0f);
    Bead b;
    b.centre_um = {10, 10, 10};
    b.radius_um = 5;
    EXPECT_EQ(glass_volume(g, {0, 0, 0}, b, {160, 145, 0.7}, 8.0, {}, {}).volume_um3, 0.0);
}

}  // namespace
}  // namespace tomodem
