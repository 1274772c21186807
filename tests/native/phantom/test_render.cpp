// Truth and image agree: a single known sphere (and an ellipsoid, and a bead
// with a bubble) rendered alone has its gray-level centroid and volume where
// the truth says.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "tomodem/phantom.hpp"

namespace tomodem {
namespace {

// A scene with one bead in an empty field, no container in view (the
// cylinder is far outside, the plate far below).
PhantomScene single_bead_scene(const PhantomBead& b, std::size_t n, double voxel) {
    PhantomScene sc;
    sc.dims = {n, n, n};
    sc.spacing = {voxel, voxel, voxel};
    sc.container.axis_point_um = {0.5 * n * voxel, 0.5 * n * voxel, -1e6};
    sc.container.axis_dir = {0, 0, 1};
    sc.container.radius_um = 1e7;
    sc.container.bottom_point_um = sc.container.axis_point_um;
    sc.container.bottom_normal = {0, 0, 1};
    sc.container.hole_center_um = sc.container.axis_point_um;
    sc.beads = {b};
    return sc;
}

PhantomBead sphere(Vec3 c, double r) {
    PhantomBead b;
    b.bead.id = 1;
    b.bead.centre_um = c;
    b.bead.radius_um = r;
    b.bead.shape = "sphere";
    b.collision_radius_um = r;
    b.semi_axes_um = {r, r, r};
    return b;
}

RenderParams quiet() {
    RenderParams p;
    p.noise_sigma_gray = 0;
    p.ring_count = 0;
    p.splash_per_mm3 = 0;
    p.drift_gray_per_mm = 0;
    return p;  // PSF, partial volume and phase fringe stay on
}

struct Moments {
    double volume_vox = 0;  // sum of (g - void) / (glass - void)
    Vec3 centroid_vox{};    // in voxel-centre coordinates (i + 0.5, ...)
};

Moments moments(const Volume<std::uint8_t>& v, const RenderParams& p) {
    Moments m;
    double s = 0, sx = 0, sy = 0, sz = 0;
    for (std::size_t k = 0; k < v.nz(); ++k)
        for (std::size_t j = 0; j < v.ny(); ++j)
            for (std::size_t i = 0; i < v.nx(); ++i) {
                const double w = (v(i, j, k) - p.void_gray) / (p.glass_gray - p.void_gray);
                s += w;
                sx += w * (i + 0.5);
                sy += w * (j + 0.5);
                sz += w * (k + 0.5);
            }
    m.volume_vox = s;
    m.centroid_vox = {sx / s, sy / s, sz / s};
    return m;
}

constexpr double kPi = std::numbers::pi;

TEST(PhantomRender, KnownSphereNoiseOffHasCentroidWithin002VoxelAndVolumeWithinHalfPercent) {
    const double voxel = 4.0, r_vox = 10.3;
    const Vec3 c_vox = {20.37, 19.81, 20.55};  // off the voxel grid on purpose
    const auto b = sphere({c_vox[0] * voxel, c_vox[1] * voxel, c_vox[2] * voxel}, r_vox * voxel);
    const auto p = quiet();
    const auto img = render_volume(single_bead_scene(b, 41, voxel), p, 1);
    const auto m = moments(img, p);
    const double v_true = 4.0 / 3.0 * kPi * r_vox * r_vox * r_vox;
    EXPECT_NEAR(m.volume_vox / v_true, 1.0, 0.005);
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(m.centroid_vox[a], c_vox[a], 0.02) << "axis " << a;
    // The fringe is really there: bright just inside the surface, dark outside.
    const int ci = static_cast<int>(c_vox[0]), cj = static_cast<int>(c_vox[1]), ck = static_cast<int>(c_vox[2]);
    int inside_max = 0, outside_min = 255;
    for (int i = 0; i < 41; ++i) {
        const double d = std::abs(i + 0.5 - c_vox[0]) - r_vox;
        if (d > -1.5 && d < -0.3) inside_max = std::max<int>(inside_max, img(i, cj, ck));
        if (d > 0.3 && d < 1.5) outside_min = std::min<int>(outside_min, img(i, cj, ck));
    }
    (void)ci;
    EXPECT_GT(inside_max, p.glass_gray + 5);
    EXPECT_LT(outside_min, p.void_gray - 5);
}

TEST(PhantomRender, KnownSphereWithoutBlurStillAntiAliased) {
    // PSF off: the voxel-box integration alone (sigma = h / sqrt(12)) keeps
    // volume and centroid, which a binary rendering cannot to 0.5 %.
    const double voxel = 5.0, r_vox = 8.6;
    const Vec3 c_vox = {15.21, 14.93, 15.64};
    auto p = quiet();
    p.psf_sigma_um = 0;
    p.fringe_gray = 0;
    const auto img = render_volume(single_bead_scene(sphere({c_vox[0] * voxel, c_vox[1] * voxel, c_vox[2] * voxel}, r_vox * voxel), 31, voxel), p, 1);
    const auto m = moments(img, p);
    EXPECT_NEAR(m.volume_vox / (4.0 / 3.0 * kPi * std::pow(r_vox, 3)), 1.0, 0.005);
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(m.centroid_vox[a], c_vox[a], 0.02);
}

TEST(PhantomRender, KnownSphereWithPaperNoiseWithinFiveSigmaOfTruth) {
    // sigma 14 gray against a contrast of 15: the gray-level volume over the
    // 48^3 box has a standard deviation of sqrt(N) * 14 / 15 voxels, the
    // centroid about sigma_V * L / sqrt(12) / V per axis; 5 sigma tolerances.
    const double voxel = 4.0, r_vox = 20.0;
    const std::size_t n = 48;
    const Vec3 c_vox = {24.3, 23.8, 24.1};
    auto p = quiet();
    p.noise_sigma_gray = 14.0;
    const auto img = render_volume(single_bead_scene(sphere({c_vox[0] * voxel, c_vox[1] * voxel, c_vox[2] * voxel}, r_vox * voxel), n, voxel), p, 7);
    const auto m = moments(img, p);
    const double v_true = 4.0 / 3.0 * kPi * std::pow(r_vox, 3);
    const double sd_v = std::sqrt(static_cast<double>(n * n * n)) * 14.0 / 15.0;
    EXPECT_NEAR(m.volume_vox, v_true, 5 * sd_v);  // 5 sd = 3.4 % of the volume
    const double sd_c = sd_v * n / std::sqrt(12.0) / v_true;
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(m.centroid_vox[a], c_vox[a], 5 * sd_c + 0.02) << "axis " << a;
}

TEST(PhantomRender, NoiseHasTheRequestedStandardDeviation) {
    auto p = quiet();
    p.noise_sigma_gray = 14.0;
    p.fringe_gray = 0;
    PhantomBead far = sphere({-1e5, -1e5, -1e5}, 10);
    const auto img = render_volume(single_bead_scene(far, 40, 4.0), p, 3);
    double s = 0, s2 = 0;
    for (auto g : img.values()) {
        s += g;
        s2 += double(g) * g;
    }
    const double n = static_cast<double>(img.size());
    const double mean = s / n, sd = std::sqrt(s2 / n - mean * mean);
    EXPECT_NEAR(mean, p.void_gray, 0.1);
    // Rounding to integers adds 1/12 gray^2.
    EXPECT_NEAR(sd, std::sqrt(14.0 * 14.0 + 1.0 / 12.0), 0.14);  // 1 %
}

TEST(PhantomRender, BubbleRemovesItsVolumeAndShiftsTheCentroidAsTheTruthSays) {
    const double voxel = 4.0, r = 12.0 * voxel, rb = 4.0 * voxel;
    const Vec3 c = {20.4 * voxel, 20.1 * voxel, 19.7 * voxel};
    auto b = sphere(c, r);
    b.bubble_radius_um = rb;
    b.bubble_centre_um = {c[0] + 5.0 * voxel, c[1] - 2.0 * voxel, c[2] + 1.0 * voxel};
    const auto p = quiet();
    const auto m = moments(render_volume(single_bead_scene(b, 41, voxel), p, 1), p);
    const double vb = 4.0 / 3.0 * kPi * std::pow(12.0, 3), vh = 4.0 / 3.0 * kPi * std::pow(4.0, 3);
    EXPECT_NEAR(m.volume_vox / (vb - vh), 1.0, 0.005);
    // Mass centre of the glass: the bead's centre moved away from the bubble.
    for (int a = 0; a < 3; ++a) {
        const double expect = (vb * c[a] - vh * b.bubble_centre_um[a]) / (vb - vh) / voxel;
        EXPECT_NEAR(m.centroid_vox[a], expect, 0.02) << "axis " << a;
    }
}

TEST(PhantomRender, EllipsoidVolumeIsItsVolumeEquivalentSphere) {
    const double voxel = 4.0, r = 10.0 * voxel, q = 1.3;
    PhantomBead b = sphere({22.2 * voxel, 21.6 * voxel, 22.9 * voxel}, r);
    b.bead.shape = "ellipsoid";
    b.semi_axes_um = {r * std::cbrt(q * q), r / std::cbrt(q), r / std::cbrt(q)};
    const double t = 0.7;  // long axis rotated in the x-y plane
    b.rotation = {std::cos(t), -std::sin(t), 0, std::sin(t), std::cos(t), 0, 0, 0, 1};
    b.collision_radius_um = b.semi_axes_um[0];
    const auto p = quiet();
    const auto img = render_volume(single_bead_scene(b, 45, voxel), p, 1);
    const auto m = moments(img, p);
    EXPECT_NEAR(m.volume_vox / (4.0 / 3.0 * kPi * 1000.0), 1.0, 0.005);
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(m.centroid_vox[a], b.bead.centre_um[a] / voxel, 0.02);
    // Elongated along (cos t, sin t, 0): the second moment there is q^2 larger.
    double mlong = 0, mshort = 0, s = 0;
    for (std::size_t k = 0; k < img.nz(); ++k)
        for (std::size_t j = 0; j < img.ny(); ++j)
            for (std::size_t i = 0; i < img.nx(); ++i) {
                const double w = (img(i, j, k) - p.void_gray) / (p.glass_gray - p.void_gray);
                const double dx = i + 0.5 - m.centroid_vox[0], dy = j + 0.5 - m.centroid_vox[1];
                const double along = dx * std::cos(t) + dy * std::sin(t), across = -dx * std::sin(t) + dy * std::cos(t);
                mlong += w * along * along;
                mshort += w * across * across;
                s += w;
            }
    // a^2 / b^2 = q^2; the blur adds sigma^2 to both moments (under 1 %).
    EXPECT_NEAR(mlong / mshort, q * q, 0.03 * q * q);
}

}  // namespace
}  // namespace tomodem
