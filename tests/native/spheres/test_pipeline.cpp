// The detection chain on small synthetic tomographs with known beads: each
// hard case of issue 4 gives the right answer or a clear error.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <set>

#include "spheres/synthetic.hpp"
#include "tomodem/segment.hpp"

namespace tomodem {
namespace {

using testing::render;
using testing::touching_lattice;
using testing::SynthBead;
using testing::SynthOptions;

struct Match {
    int found = 0, missed = 0, extra = 0;
    double rms_c = 0, rms_r = 0, bias_r = 0, max_c = 0;
};

// Pairs every truth bead with the nearest detected centre (within half a radius).
Match match(const std::vector<SynthBead>& truth, const BeadList& got, double vox = 1.0) {
    Match m;
    std::vector<int> used(got.size(), 0);
    for (const auto& t : truth) {
        int best = -1;
        double bd = 1e30;
        for (std::size_t g = 0; g < got.size(); ++g) {
            const double d = std::hypot(got[g].centre_um[0] / vox - t.x, got[g].centre_um[1] / vox - t.y,
                                        got[g].centre_um[2] / vox - t.z);
            if (d < bd) bd = d, best = static_cast<int>(g);
        }
        const double req = t.r * std::cbrt(t.ax * t.ay * t.az);
        if (best < 0 || bd > 0.5 * req) {
            ++m.missed;
            continue;
        }
        used[best] = 1;
        ++m.found;
        const double dr = got[best].radius_um / vox - req;
        m.rms_c += bd * bd;
        m.rms_r += dr * dr;
        m.bias_r += dr;
        m.max_c = std::max(m.max_c, bd);
    }
    for (int u : used) m.extra += !u;
    if (m.found) {
        m.rms_c = std::sqrt(m.rms_c / m.found);
        m.rms_r = std::sqrt(m.rms_r / m.found);
        m.bias_r /= m.found;
    }
    std::printf("found %d missed %d extra %d | centre rms %.4f max %.4f | radius rms %.4f bias %+.4f (voxels)\n",
                m.found, m.missed, m.extra, m.rms_c, m.max_c, m.rms_r, m.bias_r);
    return m;
}

TEST(Segment, FindsEveryBeadOfATouchingLatticeAtPaperNoise) {
    SynthOptions o;
    o.nx = o.ny = o.nz = 48;
    o.fringe = 18;
    const auto truth = touching_lattice(9.5, 0.3, 48);
    const auto g = render(truth, o);
    SegmentOptions so;
    const auto r = segment_volume(g, so);
    const Match m = match(truth, r.beads);
    EXPECT_EQ(m.found, 8);
    EXPECT_EQ(m.extra, 0);
    // Noise 14 on a contrast of 15 at R = 9.5: the Cramer-Rao bound of the
    // centre is about 0.1 voxel per axis; require 0.25 voxel.
    EXPECT_LT(m.rms_c, 0.25);
    EXPECT_LT(std::abs(m.bias_r), 0.1);
}

}  // namespace
}  // namespace tomodem

namespace tomodem {
namespace {

SegmentResult run(const Volume<float>& g, SegmentOptions so = {}) { return segment_volume(g, so); }

TEST(Segment, BeadsTouchingOverAWideContactAreTwoBeads) {
    SynthOptions o;
    o.nx = 56, o.ny = o.nz = 36;
    // Centres 15 voxels apart, radius 9.5: the contact disk has radius 5.5.
    const std::vector<SynthBead> truth{{20.5, 18, 18, 9.5}, {35.5, 18.3, 18, 9.5}};
    const auto r = run(render(truth, o));
    const Match m = match(truth, r.beads);
    EXPECT_EQ(m.found, 2);
    EXPECT_EQ(m.extra, 0);
    EXPECT_LT(m.rms_c, 0.3);
    EXPECT_LT(m.rms_r, 0.3);
}

TEST(Segment, BeadTouchingTheWallIsFoundAndFittedWithoutTheWall) {
    SynthOptions o;
    o.nx = o.ny = 72;
    o.nz = 40;
    o.wall_r = 30;
    o.wall_thickness = 5;
    o.fringe = 18;
    // The first bead touches the wall (centre 21 from the axis, radius 9).
    const std::vector<SynthBead> truth{{36 - 21, 36, 20, 9}, {40, 38, 20, 9.5}};
    const auto r = run(render(truth, o));
    ASSERT_TRUE(r.report.preprocess.wall.found);
    const Match m = match(truth, r.beads);
    EXPECT_EQ(m.found, 2);
    EXPECT_EQ(m.extra, 0);
    EXPECT_LT(m.max_c, 0.35);
    EXPECT_LT(m.rms_r, 0.25);
}

TEST(Segment, BeadCutByTheBorderIsKeptFlaggedAndRefined) {
    SynthOptions o;
    o.nx = o.ny = o.nz = 40;
    o.noise = 8;
    const std::vector<SynthBead> truth{{4.0, 20, 20, 10}, {26, 20, 20, 9}};
    const auto r = run(render(truth, o));
    const Match m = match(truth, r.beads);
    EXPECT_EQ(m.found, 2);
    int border = 0;
    for (const Bead& b : r.beads) {
        if (b.status == BeadStatus::Flagged && b.flag_reason == "border") {
            ++border;
            // Six tenths of the bead are outside the image; the visible surface still fits.
            EXPECT_NEAR(b.centre_um[0], 4.0, 0.4);
            EXPECT_NEAR(b.radius_um, 10.0, 0.4);
        }
    }
    EXPECT_EQ(border, 1);
    EXPECT_EQ(r.report.fit.border, 1u);
}

TEST(Segment, BeadWithALargeBubbleIsOneBeadOfItsOuterRadius) {
    SynthOptions o;
    o.nx = o.ny = o.nz = 40;
    std::vector<SynthBead> truth{{20, 20, 20, 11}};
    truth[0].bubble_r = 6;  // 16% of the volume
    truth[0].bubble_off = {1.5, -1, 0};
    const auto r = run(render(truth, o));
    ASSERT_EQ(r.beads.size(), 1u);
    EXPECT_NEAR(r.beads[0].radius_um, 11.0, 0.3);
    EXPECT_NEAR(r.beads[0].centre_um[0], 20.0, 0.3);
    EXPECT_EQ(r.beads[0].status, BeadStatus::Auto);
}

TEST(Segment, AsphericalBeadIsOneBeadAtItsCentroid) {
    SynthOptions o;
    o.nx = o.ny = 40;
    o.nz = 48;
    SynthBead e{20, 20, 24, 9};
    e.az = 1.3;  // prolate, axis ratio 1.3 as the phantom's
    const auto r = run(render({e}, o));
    ASSERT_EQ(r.beads.size(), 1u);
    const double req = 9 * std::cbrt(1.3);
    EXPECT_NEAR(r.beads[0].centre_um[2], 24.0, 0.5);
    // The sphere fit of an ellipsoid lies between its semi-axes, near r_eq.
    EXPECT_NEAR(r.beads[0].radius_um, req, 0.06 * req);
}

TEST(Segment, EmptyVolumeGivesNoBeads) {
    SynthOptions o;
    o.nx = o.ny = o.nz = 32;
    const auto r = run(render({}, o));
    EXPECT_TRUE(r.beads.empty());
    EXPECT_FALSE(r.report.notes.empty());
}

TEST(Segment, AllGlassVolumeGivesNoBeadsOrAClearError) {
    SynthOptions o;
    o.nx = o.ny = o.nz = 32;
    o.void_level = 160;
    const auto g = render({}, o);
    EXPECT_TRUE(run(g).beads.empty());  // one phase: nothing to separate
    SegmentOptions so;
    so.preprocess.threshold = 100;  // forced: everything is glass
    try {
        run(g, so);
        FAIL() << "expected InvalidInput";
    } catch (const InvalidInput& e) {
        EXPECT_NE(std::string(e.what()).find("all-glass"), std::string::npos) << e.what();
    }
}

TEST(Segment, OneSliceVolumeIsRefusedWithAClearMessage) {
    Volume<uint8_t> v(Dims{40, 40, 1}, Spacing{4, 4, 4}, 150);
    try {
        segment_volume(v, {});
        FAIL() << "expected InvalidInput";
    } catch (const InvalidInput& e) {
        EXPECT_NE(std::string(e.what()).find("3 columns, rows and slices"), std::string::npos) << e.what();
    }
}

TEST(Segment, SixteenBitInputGivesTheSameBeads) {
    SynthOptions o;
    o.nx = o.ny = o.nz = 44;
    const auto truth = touching_lattice(9, 0.4, 44, 3);
    const auto g = render(truth, o);
    Volume<uint16_t> g16(g.dims(), Spacing{4, 4, 4});
    for (std::size_t p = 0; p < g.size(); ++p)
        g16.data()[p] = static_cast<uint16_t>(std::clamp(std::lround(g.data()[p] * 256.0), 0L, 65535L));
    const auto r = segment_volume(g16, {});
    const Match m = match(truth, r.beads, 4.0);
    EXPECT_EQ(m.found, 8);
    EXPECT_EQ(m.extra, 0);
    EXPECT_LT(m.rms_c, 0.25);
    EXPECT_LT(m.rms_r, 0.2);
}

TEST(Segment, SameBeadsWithOneOrTwoThreadsAndWithoutRefinementOnlyCoarser) {
    SynthOptions o;
    o.nx = o.ny = o.nz = 44;
    const auto truth = touching_lattice(9, 0.4, 44, 5);
    const auto g = render(truth, o);
    SegmentOptions a, b, c;
    a.threads = 1;
    b.threads = 2;
    c.refine = false;
    const auto ra = run(g, a), rb = run(g, b), rc = run(g, c);
    ASSERT_EQ(ra.beads.size(), rb.beads.size());
    for (std::size_t i = 0; i < ra.beads.size(); ++i) {
        EXPECT_EQ(ra.beads[i].centre_um, rb.beads[i].centre_um);
        EXPECT_EQ(ra.beads[i].radius_um, rb.beads[i].radius_um);
    }
    const Match refined = match(truth, ra.beads), coarse = match(truth, rc.beads);
    EXPECT_EQ(coarse.found, 8);
    EXPECT_LT(refined.rms_c, coarse.rms_c);
    EXPECT_LT(refined.rms_r, coarse.rms_r);
}

TEST(Segment, DownsampledDetectionRefinedAtFullResolution) {
    SynthOptions o;
    o.nx = o.ny = o.nz = 48;
    o.fringe = 18;
    const auto truth = touching_lattice(10, 0.3, 48, 9);
    SegmentOptions so;
    so.downsample = 2;
    const auto r = run(render(truth, o), so);
    EXPECT_EQ(r.report.downsample, 2);
    const Match m = match(truth, r.beads);
    EXPECT_EQ(m.found, 8);
    EXPECT_EQ(m.extra, 0);
    EXPECT_LT(m.rms_c, 0.25);
    EXPECT_LT(std::abs(m.bias_r), 0.1);
}

TEST(Segment, ReportHoldsCountsEstimatesAndStages) {
    SynthOptions o;
    o.nx = o.ny = o.nz = 40;
    const auto r = run(render(touching_lattice(8.5, 0.5, 40), o));
    const auto j = to_json(r.report);
    EXPECT_EQ(j["counts"]["found"], r.beads.size());
    for (const char* k : {"noise_sigma_gray", "denoise_sigma_um", "threshold_gray", "bead_radius_um", "watershed_h_um"})
        EXPECT_TRUE(j["estimates"].contains(k)) << k;
    EXPECT_NEAR(j["estimates"]["noise_sigma_gray"].get<double>(), 14.0, 1.0);
    EXPECT_NEAR(j["estimates"]["bead_radius_um"].get<double>(), 8.5, 1.5);
    std::set<std::string> stages;
    for (const auto& s : j["stages"]) stages.insert(s["stage"].get<std::string>());
    for (const char* s : {"preprocess", "distance_map", "watershed", "fit_spheres", "refine"}) EXPECT_TRUE(stages.count(s)) << s;
}

}  // namespace
}  // namespace tomodem

namespace tomodem {
namespace {

// Detection loses beads below ~8 voxels of radius (medium at 1/2 scale:
// 99.2 % found, against 99.9 % at full scale): an explicit coarse scale is
// kept but warned about.
TEST(Segment, WarnsWhenBeadsAreSmallAtTheDetectionScale) {
    SynthOptions o;
    o.nx = o.ny = o.nz = 48;
    o.fringe = 18;
    const auto g = render(touching_lattice(10, 0.3, 48, 9), o);
    SegmentOptions so;
    so.downsample = 2;  // R 5 voxels at detection
    const auto r = segment_volume(g, so);
    EXPECT_EQ(r.report.downsample, 2);
    EXPECT_NEAR(r.report.detection_radius_vox, 5.0, 1.0);
    ASSERT_EQ(r.report.warnings.size(), 1u);
    EXPECT_NE(r.report.warnings[0].find("below 8 voxels"), std::string::npos) << r.report.warnings[0];
    EXPECT_EQ(to_json(r.report)["warnings"].size(), 1u);
    so.downsample = 1;  // R 10 voxels: no warning
    const auto full = segment_volume(g, so);
    EXPECT_TRUE(full.report.warnings.empty());
    EXPECT_NEAR(full.report.detection_radius_vox, 10.0, 1.0);
}

// The automatic scale (here forced coarse by a tiny voxel budget) goes finer
// again when it would leave beads under 8 voxels and memory allows.
TEST(Segment, AutomaticDownsampleKeepsBeadsAtLeastEightVoxels) {
    SynthOptions o;
    o.nx = o.ny = o.nz = 48;
    o.fringe = 18;
    const auto truth = touching_lattice(10, 0.3, 48, 9);
    const auto g = render(truth, o);
    SegmentOptions so;
    so.auto_max_voxels = 20000;  // 48^3 / 8 = 13824: the voxel rule alone picks K = 2 (R 5)
    const auto r = segment_volume(g, so);
    EXPECT_EQ(r.report.downsample, 1);
    EXPECT_TRUE(r.report.warnings.empty());
    ASSERT_FALSE(r.report.notes.empty());
    EXPECT_NE(r.report.notes[0].find("automatic downsample 2 -> 1"), std::string::npos) << r.report.notes[0];
    const Match m = match(truth, r.beads);
    EXPECT_EQ(m.found, 8);
    EXPECT_EQ(m.extra, 0);
}

}  // namespace
}  // namespace tomodem

namespace tomodem {
namespace {

// A bright splash (a blob brighter than half way to the wall) lying on a bead
// inside the container: only bright regions connected to the wall, plate or
// tube are excluded, so the bead stays (with the margin the splash's exclusion
// used to delete whole beads of the phantoms).
// A 72 x 72 x 40 image in a container of radius 30 voxels (wall 5 voxels),
// with the phase-contrast fringe: the splash tests' scene.
SynthOptions walled_scene() {
    SynthOptions o;
    o.nx = o.ny = 72;
    o.nz = 40;
    o.wall_r = 30;
    o.wall_thickness = 5;
    o.fringe = 18;
    return o;
}

// Adds a splash to g: a Gaussian blob of +70 gray, sigma voxels wide, at (x, y, z).
void add_splash(Volume<float>& g, double x, double y, double z, double sigma) {
    for (std::size_t k = 0; k < g.nz(); ++k)
        for (std::size_t j = 0; j < g.ny(); ++j)
            for (std::size_t i = 0; i < g.nx(); ++i) {
                const double q = std::pow(i + 0.5 - x, 2) + std::pow(j + 0.5 - y, 2) + std::pow(k + 0.5 - z, 2);
                g(i, j, k) += static_cast<float>(70.0 * std::exp(-0.5 * q / (sigma * sigma)));
            }
}

TEST(Segment, BrightSplashOnABeadDoesNotDeleteTheBead) {
    const SynthOptions o = walled_scene();
    const std::vector<SynthBead> truth{{30, 36, 20, 9.5}, {46, 38, 20, 9}};
    auto g = render(truth, o);
    add_splash(g, 31, 36, 20, 3);  // at the first bead's centre
    SegmentOptions so;
    so.keep_stages = true;
    const auto r = segment_volume(g, so);
    ASSERT_TRUE(r.report.preprocess.wall.found);
    EXPECT_GT(r.report.preprocess.bright_level, 0.0);
    EXPECT_EQ(r.binary(31, 36, 20), 255);  // the splash is glass, not excluded
    const Match m = match(truth, r.beads);
    EXPECT_EQ(m.found, 2);
    EXPECT_EQ(m.extra, 0);
    EXPECT_LT(m.max_c, 0.6);
}

// A fit centred in the plate's body outside its hole goes; one in the hole,
// one above the plate and one in its first or last slice stay.
TEST(Segment, FitsInsideThePlatesBodyAreDropped) {
    PreprocessReport pre;
    pre.wall.found = true;
    pre.wall.cx0 = pre.wall.cy0 = 40;  // the axis at (400, 400) um, 10 um voxels
    pre.plate_slice_begin = 0, pre.plate_slice_end = 30;
    pre.plate_hole_radius_um = 100;
    const Spacing det{10, 10, 10};
    BeadList beads{Bead{1, {600, 400, 150}, 40}, Bead{2, {450, 420, 150}, 40}, Bead{3, {600, 400, 350}, 40},
                   Bead{4, {600, 400, 5}, 40}, Bead{5, {600, 400, 298}, 40}};
    EXPECT_EQ(drop_beads_in_plate(beads, pre, det), 1u);
    ASSERT_EQ(beads.size(), 4u);
    EXPECT_EQ(beads[0].id, 2);
    PreprocessReport none = pre;
    none.plate_slice_end = 0;  // no plate found
    BeadList b{Bead{1, {600, 400, 150}, 40}};
    EXPECT_EQ(drop_beads_in_plate(b, none, det), 0u);
}

// `small`'s bead 146 in miniature: a wide splash on a bead at the wall. The
// bright exclusion grows the splash's core by the wall margin, the grown
// blob meets the outside, and it leaves the inside with most of the bead's
// glass; the recovery finds the bead in the glass the exclusion took, and
// fits it beside its splash.
TEST(Segment, BeadUnderASplashAtTheWallIsRecovered) {
    const SynthOptions o = walled_scene();
    // The first bead touches the wall, the second rests against it.
    const std::vector<SynthBead> truth{{36 - 21, 36, 20, 9}, {36 - 2.5, 37, 20, 9.5}, {47, 22, 20, 9}};
    auto g = render(truth, o);
    // Between the first bead's centre and the wall (at sigma 5 the bead is
    // lost either way).
    add_splash(g, 10, 36, 20, 4);
    const auto r = run(g);
    ASSERT_TRUE(r.report.preprocess.wall.found);
    const Match m = match(truth, r.beads);
    EXPECT_EQ(m.found, 3);
    EXPECT_EQ(m.extra, 0);
    EXPECT_LT(m.max_c, 0.6);
    SegmentOptions without;
    without.recover_missed = false;
    EXPECT_EQ(match(truth, segment_volume(g, without).beads).found, 2);  // what the detection alone finds
}

}  // namespace
}  // namespace tomodem

namespace tomodem {
namespace {

// At 1/2 scale beads of 10 voxels are 5 there: the Gaussian on the block
// mean tops the block's own smoothing (a Gaussian of 2 / sqrt 12 scan
// voxels) up to one scan voxel (PreprocessOptions::block_mean), and pressed
// beads stay apart. Pressed 3 x 3 x 3 lattices at the paper's noise and the
// phantoms' blur, four seeds. (These lattices stay apart at two scan voxels
// too; on the random packings of `medium` the noise rule's one detection
// voxel found 891 of 1000 and this rule 993: bench section 30.)
TEST(Segment, AtHalfScaleTheBlockRuleKeepsPressedBeadsApart) {
    using testing::add_match_errors;
    using testing::MatchErrors;
    MatchErrors m;
    for (unsigned seed = 1; seed <= 4; ++seed) {
        SynthOptions o;
        o.nx = o.ny = o.nz = 64;
        o.fringe = 18;
        o.seed = seed;
        o.psf_sigma = 1.05;  // the phantoms' scanner blur, 29 um at 27.5 um voxels
        const auto truth = touching_lattice(9.5, -0.3, 64, seed, 3);
        SegmentOptions so;
        so.downsample = 2;
        const auto r = segment_volume(render(truth, o), so);
        EXPECT_NEAR(r.report.preprocess.sigma_um, std::sqrt(1.0 - 4.0 / 12.0), 1e-9);  // scan voxels of 1 um
        add_match_errors(truth, r.beads, m);
    }
    EXPECT_EQ(m.found, 108);
    EXPECT_LT(std::sqrt(m.sc / m.found), 0.1);  // centre RMS after refinement, scan voxels (measured 0.051)
}

}  // namespace
}  // namespace tomodem
