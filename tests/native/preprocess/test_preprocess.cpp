// Preprocessing: filters, estimates and the binary on synthetic tomographs at
// the paper's noise (void 145, glass 160, sigma 14).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <random>

#include "spheres/synthetic.hpp"
#include "tomodem/preprocess.hpp"

namespace tomodem {
namespace {

using testing::render;
using testing::SynthBead;
using testing::SynthOptions;

// Fraction of voxels whose class differs from the truth (centres inside a bead).
double misclassified(const Volume<uint8_t>& got, const Volume<uint8_t>& truth) {
    std::size_t bad = 0;
    for (std::size_t p = 0; p < got.size(); ++p) bad += (got.data()[p] != 0) != (truth.data()[p] != 0);
    return double(bad) / double(got.size());
}

std::vector<SynthBead> four_beads() {
    return {{12, 12, 12, 8}, {29, 13, 12, 8.5}, {13, 29, 27, 9}, {29, 28, 27, 7.5}};
}

TEST(GaussianFilter, ImpulseResponseIsTheSampledKernelAndMassIsKept) {
    Volume<float> v(Dims{21, 21, 21}, Spacing{2, 2, 2}, 0.0f);
    v(10, 10, 10) = 1000.0f;
    const auto g = gaussian_filter(v, 3.0);  // 1.5 voxels
    double sum = 0;
    for (float x : g.values()) sum += x;
    EXPECT_NEAR(sum, 1000.0, 1e-2);
    // Ratio of neighbours follows exp(-d^2 / 2 s^2) with s = 1.5 voxels.
    EXPECT_NEAR(g(11, 10, 10) / g(10, 10, 10), std::exp(-1.0 / (2 * 2.25)), 1e-4);
    EXPECT_NEAR(g(12, 11, 10) / g(10, 10, 10), std::exp(-5.0 / (2 * 2.25)), 1e-4);
    EXPECT_THROW(gaussian_filter(v, -1.0), InvalidInput);
}

TEST(NoiseEstimate, RecoversSigmaOfWhiteNoiseWithEdges) {
    SynthOptions o;
    o.nx = o.ny = o.nz = 40;
    o.noise = 14;
    const auto g = render(four_beads(), o);
    EXPECT_NEAR(estimate_noise_sigma(g), 14.0, 0.7);
}

TEST(Isodata, FindsBothLevelsAndTheMidpoint) {
    std::mt19937 rng(1);
    std::normal_distribution<float> a(145, 2), b(160, 2);
    std::vector<float> v;
    for (int i = 0; i < 30000; ++i) v.push_back(i % 3 ? a(rng) : b(rng));
    const auto L = isodata_levels(v);
    EXPECT_NEAR(L.void_level, 145, 0.3);
    EXPECT_NEAR(L.glass_level, 160, 0.3);
    EXPECT_NEAR(L.threshold, 152.5, 0.3);
    EXPECT_NEAR(L.glass_fraction, 1.0 / 3.0, 0.01);
}

// The measured comparison behind the default (docs/detection.md).
TEST(Denoise, GaussianHasTheLowestMisclassificationAtPaperNoise) {
    SynthOptions o;
    o.nx = o.ny = o.nz = 40;
    o.fringe = 18;
    const auto beads = four_beads();
    const auto g = render(beads, o);
    const auto truth = testing::truth_binary(beads, 40, 40, 40);
    double err[3];
    const DenoiseMethod m[3] = {DenoiseMethod::Gaussian, DenoiseMethod::Median, DenoiseMethod::Bilateral};
    for (int t = 0; t < 3; ++t) {
        PreprocessOptions p;
        p.denoise = m[t];
        p.sigma_um = 1.3;     // the same width for all three
        p.threshold = 152.5;  // and the same threshold: only the denoising differs
        p.fill_bubbles = false;
        err[t] = misclassified(preprocess(g, p).binary, truth);
        std::printf("%-9s misclassified %.4f\n", to_string(m[t]).c_str(), err[t]);
    }
    EXPECT_LT(err[0], err[1]);
    EXPECT_LT(err[0], err[2]);
    EXPECT_LT(err[0], 0.02);
}

TEST(Preprocess, PerLayerThresholdFollowsZDrift) {
    SynthOptions o;
    o.nx = o.ny = 40;
    o.nz = 96;
    o.z_drift = 0.25;  // 24 gray from bottom to top, more than the contrast
    std::vector<SynthBead> beads;
    for (int k = 0; k < 4; ++k)
        for (int q = 0; q < 4; ++q)
            beads.push_back({10.5 + 19 * (q % 2), 10.5 + 19 * (q / 2), 12.0 + 24 * k, 8});
    const auto g = render(beads, o);
    const auto truth = testing::truth_binary(beads, 40, 40, 96);
    PreprocessOptions layered, global;
    global.layer_um = 0;
    const double e_layer = misclassified(preprocess(g, layered).binary, truth);
    const double e_global = misclassified(preprocess(g, global).binary, truth);
    std::printf("z drift: per-layer %.4f, global %.4f misclassified\n", e_layer, e_global);
    EXPECT_LT(e_layer, 0.03);
    EXPECT_LT(e_layer, 0.5 * e_global);
}

TEST(Preprocess, FillsALargeBubbleInsideABead) {
    SynthOptions o;
    o.nx = o.ny = o.nz = 40;
    std::vector<SynthBead> beads{{20, 20, 20, 11}};
    beads[0].bubble_r = 5.5;
    beads[0].bubble_off = {1.5, 0, 0};
    const auto g = render(beads, o);
    const auto r = preprocess(g, {});
    EXPECT_EQ(r.binary(21, 20, 20), 255);  // the bubble centre is glass again
    EXPECT_GE(r.report.bubbles_filled, 1u);
    SynthBead solid = beads[0];
    solid.bubble_r = 0;
    EXPECT_LT(misclassified(r.binary, testing::truth_binary({solid}, 40, 40, 40)), 0.015);
}

TEST(Preprocess, FindsTheWallAndExcludesItAndTheOutside) {
    SynthOptions o;
    o.nx = o.ny = 64;
    o.nz = 40;
    o.wall_r = 26;
    o.wall_thickness = 4;
    o.outside_level = 150;
    const std::vector<SynthBead> beads{{32, 32, 20, 8}, {12, 32, 20, 6.5}};  // the second touches the wall
    const auto g = render(beads, o);
    const auto r = preprocess(g, {});
    ASSERT_TRUE(r.report.wall.found);
    EXPECT_NEAR(r.report.wall.inner_radius_vox, 26.0, 0.8);
    EXPECT_NEAR(r.report.wall.cx0, 32.0, 0.5);
    EXPECT_NEAR(r.report.wall.cy0, 32.0, 0.5);
    for (std::size_t k = 0; k < 40; ++k)
        for (std::size_t j = 0; j < 64; ++j)
            for (std::size_t i = 0; i < 64; ++i)
                if (std::hypot(i + 0.5 - 32, j + 0.5 - 32) > 26) {
                    ASSERT_EQ(r.binary(i, j, k), 0) << i << "," << j << "," << k;
                }
    EXPECT_EQ(r.binary(12, 32, 20), 255);  // the bead at the wall is kept
}

TEST(Preprocess, RemovesSplashesAndKeepsBeads) {
    Volume<uint8_t> b(Dims{30, 30, 30}, Spacing{}, 0);
    for (std::size_t k = 5; k < 20; ++k)
        for (std::size_t j = 5; j < 20; ++j)
            for (std::size_t i = 5; i < 20; ++i) b(i, j, k) = 255;
    b(25, 25, 25) = b(26, 25, 25) = 255;
    const auto [n, v] = remove_small_components(b, 8);
    EXPECT_EQ(n, 1u);
    EXPECT_EQ(v, 2u);
    EXPECT_EQ(b(25, 25, 25), 0);
    EXPECT_EQ(b(10, 10, 10), 255);
}

// The row-run labelling against a plain voxel flood fill on random volumes
// (many components of every shape, touching the border and the excluded voxels).
struct Reference {
    std::vector<int> label;  // -1: not a member
    std::vector<std::uint64_t> size;
    std::vector<bool> open;
};
Reference flood_reference(const Volume<uint8_t>& b, bool fg, const std::vector<uint8_t>* ex) {
    const Dims d = b.dims();
    Reference r;
    r.label.assign(d.count(), -1);
    auto member = [&](std::size_t p) { return (b.data()[p] != 0) == fg && !(ex && (*ex)[p]); };
    for (std::size_t s = 0; s < d.count(); ++s) {
        if (!member(s) || r.label[s] >= 0) continue;
        const int id = static_cast<int>(r.size.size());
        r.size.push_back(0), r.open.push_back(false);
        std::vector<std::size_t> stack{s};
        r.label[s] = id;
        while (!stack.empty()) {
            const std::size_t p = stack.back();
            stack.pop_back();
            ++r.size[id];
            const std::size_t i = p % d.nx, j = (p / d.nx) % d.ny, k = p / d.slice();
            if (i == 0 || j == 0 || k == 0 || i + 1 == d.nx || j + 1 == d.ny || k + 1 == d.nz) r.open[id] = true;
            const std::ptrdiff_t off[6] = {-1, 1, -std::ptrdiff_t(d.nx), std::ptrdiff_t(d.nx), -std::ptrdiff_t(d.slice()),
                                           std::ptrdiff_t(d.slice())};
            const bool ok[6] = {i > 0, i + 1 < d.nx, j > 0, j + 1 < d.ny, k > 0, k + 1 < d.nz};
            for (int t = 0; t < 6; ++t) {
                if (!ok[t]) continue;
                const std::size_t q = p + off[t];
                if (ex && (*ex)[q]) r.open[id] = true;
                if (member(q) && r.label[q] < 0) r.label[q] = id, stack.push_back(q);
            }
        }
    }
    return r;
}

TEST(Components, RowRunLabellingMatchesAVoxelFloodFill) {
    std::mt19937 rng(7);
    for (int trial = 0; trial < 6; ++trial) {
        const Dims d{std::size_t(5 + trial * 7), std::size_t(3 + trial * 5), std::size_t(1 + trial * 4)};
        Volume<uint8_t> b(d, Spacing{}, 0);
        std::vector<uint8_t> ex(d.count(), 0);
        std::bernoulli_distribution glass(0.35 + 0.05 * trial), excl(0.04);
        for (std::size_t p = 0; p < d.count(); ++p) b.data()[p] = glass(rng) ? 255 : 0, ex[p] = excl(rng);
        const std::uint64_t limit = 3 + 4 * trial;
        {
            const Reference ref = flood_reference(b, true, nullptr);
            Volume<uint8_t> want = b, got = b;
            std::uint64_t comps = 0, voxels = 0;
            for (std::size_t p = 0; p < d.count(); ++p)
                if (ref.label[p] >= 0 && ref.size[ref.label[p]] < limit) want.data()[p] = 0;
            for (std::size_t c = 0; c < ref.size.size(); ++c)
                if (ref.size[c] < limit) ++comps, voxels += ref.size[c];
            const auto [n, v] = remove_small_components(got, limit);
            EXPECT_EQ(n, comps) << "trial " << trial;
            EXPECT_EQ(v, voxels) << "trial " << trial;
            EXPECT_TRUE(got.values() == want.values()) << "trial " << trial;
        }
        const std::vector<uint8_t>* masks[2] = {nullptr, &ex};
        for (const std::vector<uint8_t>* e : masks) {
            const Reference ref = flood_reference(b, false, e);
            Volume<uint8_t> want = b, got = b;
            std::uint64_t comps = 0, voxels = 0;
            for (std::size_t p = 0; p < d.count(); ++p)
                if (ref.label[p] >= 0 && !ref.open[ref.label[p]] && ref.size[ref.label[p]] <= limit) want.data()[p] = 255;
            for (std::size_t c = 0; c < ref.size.size(); ++c)
                if (!ref.open[c] && ref.size[c] <= limit) ++comps, voxels += ref.size[c];
            const auto [n, v] = fill_enclosed_air(got, limit, e);
            EXPECT_EQ(n, comps) << "trial " << trial << (e ? " excluded" : "");
            EXPECT_EQ(v, voxels) << "trial " << trial << (e ? " excluded" : "");
            EXPECT_TRUE(got.values() == want.values()) << "trial " << trial << (e ? " excluded" : "");
        }
    }
}

// Opening with a ball, against erosion and dilation voxel by voxel (outside
// the image neutral), on random volumes at radius 1, 1.5 and 2.
TEST(Opening, MatchesAVoxelByVoxelErosionAndDilation) {
    std::mt19937 rng(11);
    for (const double r : {1.0, 1.5, 2.0}) {
        const Dims d{19, 13, 9};
        Volume<uint8_t> b(d, Spacing{}, 0);
        std::bernoulli_distribution glass(0.7);
        for (auto& v : b.values()) v = glass(rng) ? 255 : 0;
        std::vector<std::array<int, 3>> ball;
        const int R = static_cast<int>(r);
        for (int z = -R; z <= R; ++z)
            for (int y = -R; y <= R; ++y)
                for (int x = -R; x <= R; ++x)
                    if (x * x + y * y + z * z <= r * r + 1e-9) ball.push_back({x, y, z});
        auto morph = [&](const Volume<uint8_t>& in, bool erode) {
            Volume<uint8_t> out(d, Spacing{}, 0);
            for (std::size_t k = 0; k < d.nz; ++k)
                for (std::size_t j = 0; j < d.ny; ++j)
                    for (std::size_t i = 0; i < d.nx; ++i) {
                        bool v = erode;
                        for (const auto& o : ball) {
                            const long x = long(i) + o[0], y = long(j) + o[1], z = long(k) + o[2];
                            if (x < 0 || y < 0 || z < 0 || x >= long(d.nx) || y >= long(d.ny) || z >= long(d.nz)) continue;
                            const bool on = in(std::size_t(x), std::size_t(y), std::size_t(z)) != 0;
                            v = erode ? v && on : v || on;
                        }
                        out(i, j, k) = v ? 255 : 0;
                    }
            return out;
        };
        const Volume<uint8_t> want = morph(morph(b, true), false);
        std::uint64_t removed = 0;
        for (std::size_t p = 0; p < b.size(); ++p) removed += b.data()[p] && !want.data()[p];
        Volume<uint8_t> got = b;
        EXPECT_EQ(open_binary(got, r), removed) << "radius " << r;
        EXPECT_TRUE(got.values() == want.values()) << "radius " << r;
        EXPECT_GT(removed, 0u);
    }
}

TEST(Preprocess, EmptyVolumeHasNoGlass) {
    SynthOptions o;
    o.nx = o.ny = o.nz = 32;
    const auto r = preprocess(render({}, o), {});
    EXPECT_EQ(r.report.glass_voxels, 0u);
    EXPECT_FALSE(r.report.levels.bimodal);
    ASSERT_FALSE(r.report.notes.empty());
}

TEST(Preprocess, AllGlassVolumeIsOnePhaseUnlessAThresholdIsGiven) {
    SynthOptions o;
    o.nx = o.ny = o.nz = 32;
    o.void_level = 160;  // everything at the glass level
    const auto g = render({}, o);
    EXPECT_EQ(preprocess(g, {}).report.glass_voxels, 0u);
    PreprocessOptions p;
    p.threshold = 152.5;
    const auto r = preprocess(g, p);
    EXPECT_GT(r.report.glass_voxels, 0.999 * g.size());
    EXPECT_TRUE(r.report.threshold_overridden);
}

TEST(Preprocess, RejectsNonFiniteVoxels) {
    Volume<float> v(Dims{4, 4, 4}, Spacing{}, 1.0f);
    v(1, 1, 1) = std::numeric_limits<float>::quiet_NaN();
    EXPECT_THROW(preprocess(v, {}), InvalidInput);
    EXPECT_THROW(parse_denoise_method("wiener"), InvalidInput);
}

TEST(Downsample, BlockMeanAndSpacing) {
    Volume<uint8_t> v(Dims{5, 4, 4}, Spacing{1, 1, 2}, 0);
    for (std::size_t p = 0; p < v.size(); ++p) v.data()[p] = static_cast<uint8_t>(p % 7);
    const auto d = downsample_mean(v, 2);
    EXPECT_EQ(d.nx(), 3u);
    EXPECT_EQ(d.spacing(), (Spacing{2, 2, 4}));
    double m = 0;
    for (std::size_t k = 0; k < 2; ++k)
        for (std::size_t j = 0; j < 2; ++j)
            for (std::size_t i = 0; i < 2; ++i) m += v(i, j, k);
    EXPECT_FLOAT_EQ(d(0, 0, 0), static_cast<float>(m / 8));
    EXPECT_FLOAT_EQ(d(2, 0, 0), static_cast<float>((v(4, 0, 0) + v(4, 1, 0) + v(4, 0, 1) + v(4, 1, 1)) / 4.0));
}

}  // namespace
}  // namespace tomodem
