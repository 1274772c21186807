// Splash blobs fitted beside a bead's edge (spheres/splash_blob_fit.cpp) and
// their use by the refinement: a wide splash over most of a bead's edge
// shell, which the mask alone leaves too little edge to fit.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "spheres/splash_blob_fit.hpp"
#include "spheres/synthetic.hpp"
#include "tomodem/preprocess.hpp"
#include "tomodem/spheres.hpp"

namespace tomodem {
namespace {

using testing::render;
using testing::SynthBead;
using testing::SynthOptions;

struct Samples {
    std::vector<double> x, y, z, e;
};

// Samples on a unit grid of a cube of half-width h about (c, c, c): the blob
// (a, s) at `at` plus Gaussian noise of sd noise.
Samples blob_samples(const double at[3], double a, double s, double noise, double c, int h, unsigned seed) {
    Samples S;
    std::mt19937 rng(seed);
    std::normal_distribution<double> n(0.0, noise);
    for (int k = -h; k <= h; ++k)
        for (int j = -h; j <= h; ++j)
            for (int i = -h; i <= h; ++i) {
                const double x = c + i, y = c + j, z = c + k;
                const double d2 = (x - at[0]) * (x - at[0]) + (y - at[1]) * (y - at[1]) + (z - at[2]) * (z - at[2]);
                S.x.push_back(x), S.y.push_back(y), S.z.push_back(z);
                S.e.push_back(a * std::exp(-0.5 * d2 / (s * s)) + n(rng));
            }
    return S;
}

// A phantom-sized splash (50 gray, 3 voxels wide) in the phantom's noise
// (14 gray), started a voxel off, 30 % low and 30 % narrow: the fit comes
// back to within 0.3 voxel and an eighth of its amplitude, a tenth of its width.
TEST(SplashBlobFit, RecoversABlobFromNoisyResiduals) {
    const double at[3] = {20.3, 19.6, 20.2};
    const Samples S = blob_samples(at, 50.0, 3.0, 14.0, 20.0, 9, 11);
    std::vector<BlobFit> blobs{blob_start({{21.1, 19.0, 20.6}, 35.0, 2.1})};
    const auto near = samples_near_blobs(blobs, S.x.data(), S.y.data(), S.z.data(), S.x.size());
    ASSERT_GT(near.size(), 500u);
    Samples N;
    for (auto t : near) N.x.push_back(S.x[t]), N.y.push_back(S.y[t]), N.z.push_back(S.z[t]), N.e.push_back(S.e[t]);
    ASSERT_TRUE(fit_blobs(blobs, N.x.data(), N.y.data(), N.z.data(), N.e.data(), N.x.size(), 1.0));
    const double off = std::hypot(blobs[0].c[0] - at[0], blobs[0].c[1] - at[1], blobs[0].c[2] - at[2]);
    std::printf("blob: centre %.3f voxel off, amplitude %.2f (50), width %.3f (3)\n", off, blobs[0].a, blobs[0].s);
    EXPECT_LT(off, 0.3);
    EXPECT_NEAR(blobs[0].a, 50.0, 6.0);
    EXPECT_NEAR(blobs[0].s, 3.0, 0.3);
}

TEST(SplashBlobFit, TooFewSamplesLeaveTheBlobsAsTheyWere) {
    const double at[3] = {5, 5, 5};
    const Samples S = blob_samples(at, 50.0, 2.0, 0.0, 5.0, 1, 1);  // 27 samples
    std::vector<BlobFit> blobs{blob_start({{5.5, 5.5, 5.5}, 30.0, 1.5})};
    EXPECT_FALSE(fit_blobs(blobs, S.x.data(), S.y.data(), S.z.data(), S.e.data(), S.x.size(), 1.0));
    EXPECT_EQ(blobs[0].a, 30.0);
    EXPECT_EQ(blobs[0].c[0], 5.5);
}

// Residuals of noise alone: no blob to find. Whatever the fit does, the blob
// it returns is a splash (of its origin's amplitude within a factor 8, of a
// plausible width, near its start) or its start, never a blob that ran off.
TEST(SplashBlobFit, ABlobOnNoiseAloneStaysAPlausibleSplash) {
    const double at[3] = {0, 0, 0};
    const Samples S = blob_samples(at, 0.0, 1.0, 14.0, 20.0, 8, 5);
    std::vector<BlobFit> blobs{blob_start({{20.0, 20.0, 20.0}, 40.0, 2.5})};
    const BlobFit start = blobs[0];
    fit_blobs(blobs, S.x.data(), S.y.data(), S.z.data(), S.e.data(), S.x.size(), 1.0);
    const BlobFit& b = blobs[0];
    const double moved = std::hypot(b.c[0] - start.c[0], b.c[1] - start.c[1], b.c[2] - start.c[2]);
    std::printf("blob on noise: amplitude %.2f width %.2f moved %.2f\n", b.a, b.s, moved);
    EXPECT_GT(b.a, 40.0 / 8);
    EXPECT_LT(b.a, 40.0 * 8);
    EXPECT_GT(b.s, 1.0 / 3.0);
    EXPECT_LT(b.s, 3.0 * start.s);
    EXPECT_LT(moved, 2.0 * start.s + 1.0);
}

TEST(SplashBlobFit, BlobsNearAShellAreThoseWhoseReachCrossesIt) {
    std::vector<SplashBlob> sp(3);
    sp[0] = {{10, 0, 0}, 50, 2};   // on the surface of the sphere of radius 10 about 0
    sp[1] = {{30, 0, 0}, 50, 2};   // 20 out: its 2-gray reach (5.1) and the shell (3) do not meet
    sp[2] = {{0, 0, 0}, 1.5, 2};   // too faint to add 2 gray anywhere
    const double c[3] = {0, 0, 0};
    const auto near = blobs_near(sp, c, 10.0, 3.0);
    ASSERT_EQ(near.size(), 1u);
    EXPECT_EQ(near[0].c[0], 10.0);
}

// A blob centred on the sphere covers the cap of its 2-gray radius rho:
// pi rho^2 of the sphere's 4 pi R^2; one at the centre wider than the
// sphere, all of it.
TEST(SplashBlobFit, ShellShareIsTheCapTheBlobCovers) {
    const double c[3] = {0, 0, 0};
    const std::vector<BlobFit> on{blob_start({{10, 0, 0}, 50, 2})};
    const double rho = 2 * std::sqrt(2 * std::log(25.0));
    EXPECT_NEAR(shell_share(on, c, 10.0), rho * rho / 400.0, 1e-12);
    EXPECT_EQ(shell_share({blob_start({{0, 0, 0}, 50, 20})}, c, 10.0), 1.0);
    EXPECT_EQ(shell_share({blob_start({{30, 0, 0}, 50, 2})}, c, 10.0), 0.0);
}

// A bead of 8 voxels under a splash 70 gray high and 4.5 voxels wide (the
// phantom's largest), its centre 2.3 voxels inside the bead's edge, as on
// `small`'s bead 146: the mask covers most of the edge shell. Measured:
// fitted beside the blob 0.145 voxel off (its neighbours 0.044), with the
// mask alone 2.5 voxels.
TEST(SplashBlobFit, ABeadUnderAWideSplashIsFittedBesideIt) {
    SynthOptions o;
    o.nx = o.ny = o.nz = 48;
    o.fringe = 18;
    o.seed = 41;
    const auto truth = testing::touching_lattice(8.0, 0.4, 48, 3);
    Volume<float> g = render(truth, o);
    const SynthBead& b0 = truth[0];
    const double dir[3] = {0.6, -0.48, 0.64};  // unit
    const double at[3] = {b0.x + (b0.r - 2.3) * dir[0], b0.y + (b0.r - 2.3) * dir[1], b0.z + (b0.r - 2.3) * dir[2]};
    for (std::size_t k = 0; k < g.nz(); ++k)
        for (std::size_t j = 0; j < g.ny(); ++j)
            for (std::size_t i = 0; i < g.nx(); ++i) {
                const double dx = i + 0.5 - at[0], dy = j + 0.5 - at[1], dz = k + 0.5 - at[2];
                g(i, j, k) += float(70.0 * std::exp(-0.5 * (dx * dx + dy * dy + dz * dz) / (4.5 * 4.5)));
            }
    const PreprocessResult pre = preprocess(g);
    ASSERT_GE(pre.splash_blobs.size(), 1u);
    auto refine = [&](bool blobs, double& e0, double& rest, std::size_t& beside) {
        BeadList beads = testing::bead_list(truth, {0.4, -0.3, 0.3}, 0.3);
        RefineOptions ro;
        ro.threads = 1;
        ro.excluded = &pre.splash_mask;
        ro.splashes = blobs ? &pre.splash_blobs : nullptr;
        const RefineReport rep = refine_beads(g, beads, ro);
        beside = rep.beside_splashes;
        e0 = testing::centre_error(beads[0], truth[0]);
        double ss = 0;
        for (std::size_t b = 1; b < truth.size(); ++b) ss += std::pow(testing::centre_error(beads[b], truth[b]), 2);
        rest = std::sqrt(ss / double(truth.size() - 1));
    };
    double e_blob, rest_blob, e_mask, rest_mask;
    std::size_t beside_blob, beside_mask;
    refine(true, e_blob, rest_blob, beside_blob);
    refine(false, e_mask, rest_mask, beside_mask);
    std::printf("bead under a wide splash: beside the blob %.3f voxel off (others %.3f, %zu beside splashes); "
                "mask alone %.3f (others %.3f)\n",
                e_blob, rest_blob, beside_blob, e_mask, rest_mask);
    EXPECT_GE(beside_blob, 1u);
    EXPECT_EQ(beside_mask, 0u);
    EXPECT_LT(e_blob, 0.25);
    EXPECT_LT(e_blob, 0.5 * e_mask);
    EXPECT_LT(rest_blob, 1.2 * rest_mask + 0.01);
}

}  // namespace
}  // namespace tomodem
