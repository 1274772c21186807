// Ring artifacts (preprocess/rings.cpp): measured against the binary image,
// taken out of the image the refinement fits. Rings as in the phantom: thin
// cylinders about the image centre, 6-10 gray, 1-1.5 voxels wide, over part
// of the slices, on a contrast of 15 with noise 14.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "spheres/synthetic.hpp"
#include "tomodem/preprocess.hpp"
#include "tomodem/segment.hpp"

namespace tomodem {
namespace {

using testing::render;
using testing::SynthBead;
using testing::SynthOptions;

struct Ring {
    double radius, width, amp;  // voxels, gray
    std::size_t k0, k1;         // slices
};

constexpr std::size_t kN = 64;  // cube side: 27 beads, enough annulus for a ring estimate

std::vector<Ring> some_rings() { return {{8.3, 1.0, 8.0, 0, 63}, {17.1, 1.5, -7.0, 5, 50}, {26.6, 1.0, 10.0, 10, 63}}; }

// A 3 x 3 x 3 lattice of touching beads of radius about 9.5, jittered by seed.
std::vector<SynthBead> lattice27(unsigned seed) { return testing::touching_lattice(9.5, 0.3, kN, seed, 3); }

double ring_at(const std::vector<Ring>& rings, double i, double j, std::size_t k, std::size_t n) {
    const double r = std::hypot(i + 0.5 - 0.5 * double(n), j + 0.5 - 0.5 * double(n));
    double v = 0;
    for (const Ring& g : rings)
        if (k >= g.k0 && k <= g.k1) v += g.amp * std::exp(-0.5 * (r - g.radius) * (r - g.radius) / (g.width * g.width));
    return v;
}

Volume<float> lattice_with_rings(unsigned seed, bool rings) {
    SynthOptions o;
    o.nx = o.ny = o.nz = kN;
    o.fringe = 18;
    o.seed = 300 + seed;
    Volume<float> g = render(lattice27(seed), o);
    if (rings) {
        const auto rs = some_rings();
        for (std::size_t k = 0; k < g.nz(); ++k)
            for (std::size_t j = 0; j < g.ny(); ++j)
                for (std::size_t i = 0; i < g.nx(); ++i) g(i, j, k) += float(ring_at(rs, double(i), double(j), k, kN));
    }
    return g;
}

// Near the rings the measured offset follows them; away from them it is
// mostly nothing. (The lattice is regular and centred, so bead edges line up
// on annuli, and the binary model lacks the fringe: a few annuli show up to
// 6 gray that are not rings; a poured packing has no such order.)
TEST(RingCorrection, MeasuresTheRingsAndLittleElse) {
    double err2 = 0, ring2 = 0;
    std::vector<double> off;
    for (unsigned seed = 1; seed <= 3; ++seed) {
        const Volume<float> g = lattice_with_rings(seed, true);
        PreprocessOptions po;
        po.measure_rings = true;
        const auto pre = preprocess(g, po);
        ASSERT_FALSE(pre.rings.offset.empty());
        Volume<float> corrected = g;
        subtract_rings(corrected, pre.rings);
        // Slices 16..44 (the window holds 13 slices: the ends of a ring blur).
        const auto rs = some_rings();
        for (std::size_t k = 16; k <= 44; ++k)
            for (std::size_t j = 0; j < g.ny(); ++j)
                for (std::size_t i = 0; i < g.nx(); ++i) {
                    const double truth = ring_at(rs, double(i), double(j), k, kN);
                    const double got = g(i, j, k) - corrected(i, j, k);
                    if (std::abs(truth) > 1.0) err2 += (got - truth) * (got - truth), ring2 += truth * truth;
                    if (std::abs(truth) < 0.1) off.push_back(std::abs(got));
                }
    }
    const double rel = std::sqrt(err2 / ring2);
    std::nth_element(off.begin(), off.begin() + off.size() / 2, off.end());
    const double off_median = off[off.size() / 2];
    std::printf("rings: RMS error of the measured offset %.2f of the rings' RMS where they exceed 1 gray; median offset "
                "where no ring is %.2f gray\n", rel, off_median);
    EXPECT_LT(rel, 0.6);  // measured 0.50 (no estimate: 1.0); the 8-voxel radial trend takes a fifth of a 1.5-voxel ring
    EXPECT_LT(off_median, 1.0);
}

double centre_rms(bool rings, bool correct) {
    testing::MatchErrors m;
    for (unsigned seed = 1; seed <= 2; ++seed) {
        const auto truth = lattice27(seed);
        SegmentOptions so;
        so.threads = 1;
        so.ring_correction = correct;
        const auto r = segment_volume(lattice_with_rings(seed, rings), so);
        testing::add_match_errors(truth, r.beads, m);
    }
    const int n = m.found;
    const double rms = std::sqrt(m.sc / std::max(1, n));
    std::printf("rings %d corrected %d: %d of 54 found, centre rms %.4f voxel\n", int(rings), int(correct), n, rms);
    EXPECT_EQ(n, 54);
    return rms;
}

// The correction brings the centres back towards the ring-free accuracy.
TEST(RingCorrection, RefinedCentresComeBackTowardsTheRingFreeAccuracy) {
    const double clean = centre_rms(false, true);
    const double bent = centre_rms(true, false);
    const double corrected = centre_rms(true, true);
    EXPECT_LT(corrected, bent);
    EXPECT_LT(corrected, 1.3 * clean + 0.005);
}

}  // namespace
}  // namespace tomodem
