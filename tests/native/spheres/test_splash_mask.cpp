// The splash mask (preprocess/splash_mask.cpp) and its use by the
// refinement: bright Gaussian splashes on bead edges, as in the phantom
// (35-70 gray, 1.5-5 voxels wide, on a contrast of 15 and noise 14), must be
// masked where they add more than a few gray, clean glass and its fringe
// must not be, and the refined centres must come back to the accuracy of a
// splash-free image. (Measured: clean 0.044, splashes unmasked 0.077,
// masked 0.047 voxel.)
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "spheres/synthetic.hpp"
#include "tomodem/preprocess.hpp"
#include "tomodem/segment.hpp"

namespace tomodem {
namespace {

using testing::render;
using testing::touching_lattice;
using testing::SynthBead;
using testing::SynthOptions;

struct Splash {
    double x, y, z, sigma, amp;  // voxels, gray
};

// Splashes centred on the edges of two of the eight beads, pointing outwards
// (about the phantom's density of one splash per 60 000 voxels).
std::vector<Splash> splashes_on_edges(const std::vector<SynthBead>& beads, double sigma, double amp) {
    std::vector<Splash> out;
    const double dirs[2][3] = {{-0.577, -0.577, -0.577}, {0.577, 0.577, 0.577}};
    for (std::size_t b : {std::size_t{0}, std::size_t{7}}) {
        const auto& d = dirs[b == 0 ? 0 : 1];
        out.push_back({beads[b].x + beads[b].r * d[0], beads[b].y + beads[b].r * d[1], beads[b].z + beads[b].r * d[2],
                       sigma, amp});
    }
    return out;
}

double splash_at(const std::vector<Splash>& sp, double x, double y, double z) {
    double v = 0;
    for (const Splash& s : sp) {
        const double q = (x - s.x) * (x - s.x) + (y - s.y) * (y - s.y) + (z - s.z) * (z - s.z);
        v += s.amp * std::exp(-0.5 * q / (s.sigma * s.sigma));
    }
    return v;
}

void add_splashes(Volume<float>& g, const std::vector<Splash>& sp) {
    for (std::size_t k = 0; k < g.nz(); ++k)
        for (std::size_t j = 0; j < g.ny(); ++j)
            for (std::size_t i = 0; i < g.nx(); ++i) g(i, j, k) += float(splash_at(sp, i + 0.5, j + 0.5, k + 0.5));
}

SynthOptions lattice_options(unsigned seed) {
    SynthOptions o;
    o.nx = o.ny = o.nz = 48;
    o.fringe = 18;
    o.seed = 200 + seed;
    return o;
}

TEST(SplashMask, CoversSplashesAndSparesCleanGlass) {
    std::size_t lifted = 0, lifted_masked = 0, clean = 0, clean_masked = 0, clean_image_masked = 0, voxels = 0;
    for (unsigned seed = 1; seed <= 3; ++seed) {
        const auto truth = touching_lattice(9.5, 0.3, 48, seed);
        Volume<float> g = render(truth, lattice_options(seed));
        const auto plain = preprocess(g);
        clean_image_masked += plain.report.splash_mask_voxels;
        const auto sp = splashes_on_edges(truth, 2.5 + 0.5 * seed, 50);
        add_splashes(g, sp);
        const auto pre = preprocess(g);
        ASSERT_EQ(pre.splash_mask.size(), g.size());
        EXPECT_GE(pre.report.splashes_masked, sp.size());
        for (std::size_t k = 0; k < g.nz(); ++k)
            for (std::size_t j = 0; j < g.ny(); ++j)
                for (std::size_t i = 0; i < g.nx(); ++i) {
                    const double a = splash_at(sp, i + 0.5, j + 0.5, k + 0.5);
                    const bool m = pre.splash_mask(i, j, k) != 0;
                    if (a > 5) ++lifted, lifted_masked += m;
                    if (a < 0.5) ++clean, clean_masked += m;
                }
        voxels += g.size();
    }
    std::printf("splash mask: %zu of %zu voxels lifted > 5 gray masked, %zu of %zu clean ones; %zu in the splash-free images\n",
                lifted_masked, lifted, clean_masked, clean, clean_image_masked);
    // The mask is sized from the smoothed blob, lower and wider than the
    // splash itself: measured 89 % of the voxels it lifts by 5 gray.
    EXPECT_GT(double(lifted_masked), 0.85 * double(lifted));
    EXPECT_LT(double(clean_masked), 0.01 * double(clean));
    EXPECT_LT(double(clean_image_masked), 0.001 * double(voxels));
}

// Detected at 1/2 (segment --downsample 2), the image is a block mean of
// the scan: a small splash (1.5 scan voxels wide, 40 gray) covers a few of
// its voxels, and the mask must still find it, smoothing and sizing blobs
// in scan voxels. Taken in the block-mean image's own voxels (1.5 and 4 of
// them), as before, it found none of these (and 46 of `medium`'s splashes
// against 179 at full scale). Measured: 4 of 6 found, 66 % of the scan
// voxels they lift by 5 gray masked, 0.54 % of the clean ones (1.8 % with
// the balls' margins in the image's own voxels).
TEST(SplashMask, FindsSmallSplashesOnABlockMeanImage) {
    std::size_t lifted = 0, lifted_masked = 0, clean = 0, clean_masked = 0, found = 0, found_own = 0, placed = 0;
    for (unsigned seed = 1; seed <= 3; ++seed) {
        const auto truth = touching_lattice(9.5, 0.3, 48, seed);
        Volume<float> g = render(truth, lattice_options(seed));
        const auto sp = splashes_on_edges(truth, 1.5, 40);
        add_splashes(g, sp);
        const Volume<float> coarse = downsample_mean(g, 2);
        PreprocessOptions po;
        po.block_mean = 2;
        const auto pre = preprocess(coarse, po);
        found_own += preprocess(coarse).report.splashes_masked;  // in its own voxels
        ASSERT_EQ(pre.splash_mask.dims(), coarse.dims());
        found += pre.report.splashes_masked, placed += sp.size();
        for (std::size_t k = 0; k < g.nz(); ++k)
            for (std::size_t j = 0; j < g.ny(); ++j)
                for (std::size_t i = 0; i < g.nx(); ++i) {
                    const double a = splash_at(sp, i + 0.5, j + 0.5, k + 0.5);
                    const bool m = pre.splash_mask(i / 2, j / 2, k / 2) != 0;
                    if (a > 5) ++lifted, lifted_masked += m;
                    if (a < 0.5) ++clean, clean_masked += m;
                }
    }
    std::printf("block mean 2: %zu splashes found of %zu placed (%zu in the image's own voxels); %zu of %zu scan voxels "
                "lifted > 5 gray masked, %zu of %zu clean ones\n",
                found, placed, found_own, lifted_masked, lifted, clean_masked, clean);
    EXPECT_GE(2 * found, placed);
    EXPECT_LT(found_own, found);
    EXPECT_GT(double(lifted_masked), 0.55 * double(lifted));
    EXPECT_LT(double(clean_masked), 0.01 * double(clean));
}

struct Rms {
    double centre = 0, radius = 0;
    int found = 0;
};

Rms refined_errors(bool with_splashes, bool mask) {
    Rms e;
    testing::MatchErrors m;
    for (unsigned seed = 1; seed <= 3; ++seed) {
        const auto truth = touching_lattice(9.5, 0.3, 48, seed);
        Volume<float> g = render(truth, lattice_options(seed));
        if (with_splashes) add_splashes(g, splashes_on_edges(truth, 2.5 + 0.5 * seed, 50));
        SegmentOptions so;
        so.threads = 1;
        so.preprocess.splash_mask = mask;
        const auto r = segment_volume(g, so);
        testing::add_match_errors(truth, r.beads, m);
    }
    e.found = m.found;
    e.centre = std::sqrt(m.sc / std::max(1, e.found));
    e.radius = std::sqrt(m.sr / std::max(1, e.found));
    std::printf("splashes %d mask %d: found %d of 24, centre rms %.4f, radius rms %.4f (voxels)\n", int(with_splashes),
                int(mask), e.found, e.centre, e.radius);
    return e;
}

// Two beads of each eight carry a splash on their edge. Without the mask their
// centres are pulled towards it; with it they come back close to the
// accuracy of the splash-free image (measured: centre RMS 0.044 voxel
// splash-free, 0.077 with the splashes unmasked, 0.047 masked).
TEST(SplashMask, RefinedCentresComeBackToTheSplashFreeAccuracy) {
    const Rms clean = refined_errors(false, true);
    const Rms bent = refined_errors(true, false);
    const Rms masked = refined_errors(true, true);
    EXPECT_EQ(masked.found, 24);
    EXPECT_LT(masked.centre, 0.75 * bent.centre);
    EXPECT_LT(masked.centre, 1.5 * clean.centre + 0.01);
    EXPECT_LT(masked.radius, 1.5 * clean.radius + 0.01);
}

}  // namespace
}  // namespace tomodem
