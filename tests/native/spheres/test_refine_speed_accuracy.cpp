// Accuracy of the sub-voxel refinement (refine_beads) after its speed-up
// (one exponential for Phi and g, stored Jacobians, a single first-round
// shell at full-resolution detection): centre and radius against the truth
// of synthetic packings, failures, and the same bytes on 1 and 2 threads.
// No timings here (bench/ and docs/detection.md hold those).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "spheres/synthetic.hpp"
#include "tomodem/container.hpp"
#include "tomodem/segment.hpp"
#include "tomodem/spheres.hpp"

namespace tomodem {
namespace {

using testing::render;
using testing::touching_lattice;
using testing::SynthBead;
using testing::SynthOptions;

struct Pooled {
    double rms_c, rms_r, bias_r;
    int found, missed;
    std::size_t failed;
};

Pooled run_lattices(int downsample, double fringe) {
    testing::MatchErrors s;
    std::size_t failed = 0;
    for (unsigned seed = 1; seed <= 4; ++seed) {
        SynthOptions o;
        o.nx = o.ny = o.nz = 48;
        o.fringe = fringe;
        o.seed = 100 + seed;
        const auto truth = touching_lattice(9.5, 0.3, 48, seed);
        SegmentOptions so;
        so.downsample = downsample;
        so.threads = 1;
        const auto r = segment_volume(render(truth, o), so);
        testing::add_match_errors(truth, r.beads, s);
        failed += r.report.refine.failed;
    }
    Pooled p{std::sqrt(s.sc / std::max(1, s.found)), std::sqrt(s.sr / std::max(1, s.found)), s.br / std::max(1, s.found),
             s.found, s.missed, failed};
    std::printf("K %d fringe %.0f: found %d missed %d failed %zu | centre rms %.4f | radius rms %.4f bias %+.4f (voxels)\n",
                downsample, fringe, p.found, p.missed, p.failed, p.rms_c, p.rms_r, p.bias_r);
    return p;
}

// Every lattice bead found and refined, errors (voxels) under the limits.
void expect_all_found_within(const Pooled& p, double rms_c, double rms_r, double bias_r) {
    EXPECT_EQ(p.found, 32);
    EXPECT_EQ(p.failed, 0u);
    EXPECT_LT(p.rms_c, rms_c);
    EXPECT_LT(p.rms_r, rms_r);
    EXPECT_LT(std::abs(p.bias_r), bias_r);
}

// 32 beads of radius 9.5 at noise 14 on a contrast of 15 with a fringe of 18
// (docs/detection.md: 0.034 voxel centre RMS on one such lattice).
TEST(RefineAccuracy, TouchingLatticesWithFringeAtFullResolution) {
    expect_all_found_within(run_lattices(1, 18), 0.06, 0.04, 0.03);
}

TEST(RefineAccuracy, TouchingLatticesWithFringeDetectedAtHalfScale) {
    expect_all_found_within(run_lattices(2, 18), 0.06, 0.04, 0.03);
}

TEST(RefineAccuracy, TouchingLatticesWithoutFringe) {
    expect_all_found_within(run_lattices(1, 0), 0.2, 0.15, 0.1);
}

// Without noise the model (its erfc, its curvature term) must give back an
// isolated blurred ball to a few thousandths of a voxel.
TEST(RefineAccuracy, NoiselessIsolatedBallIsRecoveredExactly) {
    SynthOptions o;
    o.nx = o.ny = o.nz = 40;
    o.noise = 0;
    o.supersample = 8;
    const std::vector<SynthBead> truth = {{20.3, 19.6, 20.1, 10.2}};
    const auto g = render(truth, o);
    BeadList beads(1);
    beads[0].id = 1;
    beads[0].centre_um = {20.9, 19.0, 20.6};  // half a voxel and more off
    beads[0].radius_um = 9.6;
    RefineOptions ro;
    ro.threads = 1;
    const auto rep = refine_beads(g, beads, ro);
    ASSERT_EQ(rep.refined, 1u);
    const double dc = std::hypot(beads[0].centre_um[0] - 20.3, beads[0].centre_um[1] - 19.6, beads[0].centre_um[2] - 20.1);
    const double dr = beads[0].radius_um - 10.2;
    std::printf("noiseless: centre error %.5f radius error %+.5f (voxels)\n", dc, dr);
    EXPECT_LT(dc, 0.005);
    EXPECT_LT(std::abs(dr), 0.03);
}

// A ball resting on a bright plate (45 gray above glass, three times the
// bead's contrast): the plate's blur reaches into the bead's lower edge.
// With the plate known, the samples within two blur widths of it are left
// out and the ball comes back; without, the fit reads the plate's blur as
// the bead's edge (printed, for the record).
TEST(RefineAccuracy, BallOnABrightPlateIsRecoveredWithThePlateLeftOut) {
    SynthOptions o;
    o.nx = o.ny = o.nz = 40;
    o.noise = 0;
    o.supersample = 8;
    o.psf_sigma = 1.0;
    o.plate_z = 4.0;
    const std::vector<SynthBead> truth = {{20.3, 19.6, 4.0 + 10.2 + 0.05, 10.2}};
    const auto g = render(truth, o);
    Container c;
    c.axis_point_um = {20, 20, 4};
    c.axis_dir = {0, 0, 1};
    c.radius_um = 100;
    c.bottom_point_um = {20, 20, 4};
    c.bottom_normal = {0, 0, 1};
    auto fit = [&](bool plate, double& dc, double& dr) {
        BeadList beads(1);
        beads[0].id = 1;
        beads[0].centre_um = {20.8, 19.1, truth[0].z + 0.4};
        beads[0].radius_um = 9.7;
        RefineOptions ro;
        ro.threads = 1;
        ro.container = c;
        ro.plate_known = plate;
        const auto rep = refine_beads(g, beads, ro);
        EXPECT_EQ(rep.refined, 1u);
        EXPECT_EQ(rep.plate_cut, plate);
        dc = testing::centre_error(beads[0], truth[0]);
        dr = beads[0].radius_um - truth[0].r;
    };
    double dc_cut, dr_cut, dc_all, dr_all;
    fit(true, dc_cut, dr_cut);
    fit(false, dc_all, dr_all);
    std::printf("on a plate: plate left out: centre %.4f radius %+.4f; plate used: centre %.4f radius %+.4f (voxels)\n",
                dc_cut, dr_cut, dc_all, dr_all);
    EXPECT_LT(dc_cut, 0.02);
    EXPECT_LT(std::abs(dr_cut), 0.03);
}

// A bad cut: the detection gave one bead of a packing a region a fraction of
// its size, off its centre. The fit from there fails; it is tried once more
// from the packing's median radius at the same centre and finds the bead.
TEST(RefineAccuracy, BadCutStartIsRetriedFromTheMedianRadius) {
    SynthOptions o;
    o.nx = o.ny = o.nz = 48;
    o.seed = 31;
    const auto truth = touching_lattice(9.5, 0.3, 48, 5);
    const auto g = render(truth, o);
    BeadList beads = testing::bead_list(truth);
    const std::size_t cut = 5;
    // The region's centroid, off towards its piece, and its volume-equivalent
    // radius (from this start the fit alone fails: 4.8 voxels off, R 6.8 small).
    beads[cut].centre_um[0] += 0.5 * truth[cut].r;
    beads[cut].radius_um = 0.3 * truth[cut].r;
    RefineOptions ro;
    ro.threads = 1;
    const auto rep = refine_beads(g, beads, ro);
    const double dc = testing::centre_error(beads[cut], truth[cut]);
    const double dr = beads[cut].radius_um - truth[cut].r;
    std::printf("bad cut: failed %zu, centre error %.4f radius error %+.4f (voxels)\n", rep.failed, dc, dr);
    EXPECT_EQ(rep.failed, 0u);
    EXPECT_LT(dc, 0.2);
    EXPECT_LT(std::abs(dr), 0.2);
}

TEST(RefineAccuracy, SameBytesOnOneAndTwoThreads) {
    SynthOptions o;
    o.nx = o.ny = o.nz = 48;
    o.fringe = 18;
    const auto truth = touching_lattice(9.5, 0.3, 48, 3);
    const auto g = render(truth, o);
    const BeadList start = testing::bead_list(truth, {0.4, -0.3, 0.2}, -0.3);
    BeadList a = start, b = start;
    RefineOptions o1, o2;
    o1.threads = 1;
    o2.threads = 2;
    refine_beads(g, a, o1);
    refine_beads(g, b, o2);
    for (std::size_t i = 0; i < a.size(); ++i) {
        EXPECT_EQ(a[i].centre_um, b[i].centre_um);
        EXPECT_EQ(a[i].radius_um, b[i].radius_um);
        EXPECT_EQ(a[i].quality, b[i].quality);
    }
}

}  // namespace
}  // namespace tomodem
