// Container fit from bead lists of known geometry (issue 5): exact lists,
// vertical and 1.4 degree tilted axes, noise, false detections, one-sided and
// too-few-bead cases, and an exact least-squares reference.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "packing.hpp"
#include "tomodem/container_fit.hpp"
#include "tomodem/error.hpp"

namespace tomodem {
namespace {

using test::ev;
using test::Geometry;
using test::Packing;
using test::PackingBuilder;
using test::PackingSpec;

struct Errors {
    double angle_deg, radius_um, offset_um;
};

Errors errors_of(const CylinderFit& f, const Geometry& g) {
    return {angle_between_deg(f.axis_dir, test::av(g.axis)), std::fabs(f.radius_um - g.radius),
            axis_offset_um(f.axis_point_um, f.axis_dir, test::av(g.hole_centre), test::av(g.axis), f.axis_point_um)};
}

Geometry tilted_geometry(double tilt_deg) {
    Geometry g;
    g.axis = test::tilted(tilt_deg, 30);
    g.normal = test::tilted(tilt_deg * 0.8 + 0.3, 50);  // the receptacle is tilted differently
    return g;
}

// Exact bead lists: the wall beads touch the wall exactly.
TEST(CylinderFit, ExactVerticalAxisIsRecoveredToMicrodegrees) {
    Geometry g;
    PackingSpec s;
    PackingBuilder pb(g, s);
    const Packing p = pb.build();
    const CylinderFit f = fit_cylinder(p.beads);
    const Errors e = errors_of(f, g);
    EXPECT_LT(e.angle_deg, 0.001);
    EXPECT_LT(e.radius_um, 0.01);
    EXPECT_LT(e.offset_um, 0.01);
    EXPECT_FALSE(f.ill_conditioned) << f.warning;
    EXPECT_LT(f.rms_residual_um, 1e-3);
    // Every used bead is a wall bead, and (almost) every wall bead is used.
    int wall_used = 0, wall = 0;
    for (std::size_t i = 0; i < p.beads.size(); ++i) {
        if (f.weights[i] > 0) {
            EXPECT_EQ(p.kind[i], 0) << "bead " << p.beads[i].id;
        }
        wall += p.kind[i] == 0;
        wall_used += p.kind[i] == 0 && f.weights[i] > 0;
    }
    EXPECT_GE(wall_used, int(0.95 * wall));
    EXPECT_EQ(f.n_used, wall_used);
    EXPECT_GT(f.axis_dir[2], 0.0);  // points up
}

TEST(CylinderFit, ExactTiltedAxisOfOnePointFourDegreesIsRecovered) {
    const Geometry g = tilted_geometry(1.4);
    PackingSpec s;
    s.seed = 2;
    PackingBuilder pb(g, s);
    const Packing p = pb.build();
    const CylinderFit f = fit_cylinder(p.beads);  // starts from a vertical axis
    const Errors e = errors_of(f, g);
    std::printf("[ measured ] exact, tilt 1.4 deg: angle error %.2e deg, radius error %.2e um\n", e.angle_deg,
                e.radius_um);
    EXPECT_LT(e.angle_deg, 0.001);
    EXPECT_LT(e.radius_um, 0.01);
    EXPECT_LT(e.offset_um, 0.01);
    EXPECT_NEAR(angle_between_deg(f.axis_dir, {0, 0, 1}), 1.4, 0.001);
}

TEST(CylinderFit, OnePercentNoiseOnRadiiAndCentresStaysWithinTargets) {
    for (const double tilt : {0.0, 1.4}) {
        const Geometry g = tilted_geometry(tilt);
        PackingSpec s;
        s.n_wall = 400;
        s.height = 10000;
        s.seed = 3;
        PackingBuilder pb(g, s);
        Packing p = pb.build();
        test::add_noise(p, pb);
        const CylinderFit f = fit_cylinder(p.beads);
        const Errors e = errors_of(f, g);
        std::printf("[ measured ] 1%% noise, tilt %.1f deg: angle error %.5f deg, radius error %.4f um, %d wall beads\n",
                    tilt, e.angle_deg, e.radius_um, f.n_used);
        EXPECT_LT(e.angle_deg, 0.02) << "tilt " << tilt;
        EXPECT_LT(e.radius_um, 0.5) << "tilt " << tilt;
        // Noise per residual is about sqrt(2) * 2.75 um: the fit reports it.
        EXPECT_GT(f.rms_residual_um, 2.0);
        EXPECT_LT(f.rms_residual_um, 6.0);
        // The standard errors are honest: the errors lie within 4 of them.
        EXPECT_GT(f.stderr_radius_um, 0.0);
        EXPECT_LT(e.radius_um, 4 * f.stderr_radius_um + 0.05);
        EXPECT_LT(e.angle_deg, 4 * f.stderr_axis_deg + 1e-4);
        EXPECT_LT(e.offset_um, 4 * f.stderr_axis_um + 0.05);
    }
}

TEST(CylinderFit, TwoPercentFalseDetectionsDoNotDragTheFit) {
    for (const double tilt : {0.0, 1.4}) {
        const Geometry g = tilted_geometry(tilt);
        PackingSpec s;
        s.n_wall = 400;
        s.height = 10000;
        s.seed = 4;
        PackingBuilder pb(g, s);
        Packing p = pb.build();
        test::add_noise(p, pb);
        test::add_false_detections(p, pb, g, s, 0.02);
        const CylinderFit f = fit_cylinder(p.beads);
        const Errors e = errors_of(f, g);
        EXPECT_LT(e.angle_deg, 0.02) << "tilt " << tilt;
        EXPECT_LT(e.radius_um, 0.5) << "tilt " << tilt;
        for (std::size_t i = 0; i < p.beads.size(); ++i) {
            if (p.kind[i] == 4 && f.residuals_um[i] > 20) {
                EXPECT_EQ(f.weights[i], 0.0);
            }
        }
        // A plain least-squares fit over the outermost beads (all within 1.5 r of
        // the wall, which keeps the false detections outside it) is dragged off.
        CylinderFitOptions plain;
        plain.gap_tolerance_um = 1.5 * s.r_mean;  // keep every outer false detection
        plain.robust = false;
        const CylinderFit dragged = fit_cylinder(p.beads, plain);
        std::printf("[ measured ] 1%% noise + 2%% false, tilt %.1f deg: angle error %.5f deg, radius error %.4f um; "
                    "plain least squares: %.4f deg, %.3f um\n",
                    tilt, e.angle_deg, e.radius_um, errors_of(dragged, g).angle_deg, errors_of(dragged, g).radius_um);
        EXPECT_GT(std::fabs(dragged.radius_um - g.radius), 0.5);
    }
}

TEST(CylinderFit, ExactFalseDetectionsAreIgnoredExactly) {
    const Geometry g = tilted_geometry(1.4);
    PackingSpec s;
    s.seed = 5;
    PackingBuilder pb(g, s);
    Packing p = pb.build();
    test::add_false_detections(p, pb, g, s, 0.02);
    const CylinderFit f = fit_cylinder(p.beads);
    const Errors e = errors_of(f, g);
    EXPECT_LT(e.angle_deg, 0.001);
    EXPECT_LT(e.radius_um, 0.01);
}

TEST(CylinderFit, BeadsOnOneSideOnlyAreFlaggedIllConditioned) {
    Geometry g;
    PackingSpec s;
    s.wall_arc_deg = 120;
    s.n_inner = 0;
    s.n_bottom = 0;
    s.n_tube = 0;
    s.n_wall = 150;
    s.seed = 6;
    PackingBuilder pb(g, s);
    Packing p = pb.build();
    test::add_noise(p, pb);
    const CylinderFit f = fit_cylinder(p.beads);
    EXPECT_TRUE(f.ill_conditioned);
    EXPECT_GT(f.largest_empty_arc_deg, 180.0);
    EXPECT_NE(f.warning.find("one side"), std::string::npos) << f.warning;
    // The whole-container fit refuses it unless asked to accept it.
    EXPECT_THROW(fit_container(p.beads), InvalidInput);
}

TEST(CylinderFit, FewerBeadsThanUnknownsIsAClearError) {
    Geometry g;
    PackingSpec s;
    s.n_wall = 4;
    s.n_inner = s.n_bottom = s.n_tube = 0;
    PackingBuilder pb(g, s);
    const Packing p = pb.build();
    ASSERT_EQ(p.beads.size(), 4u);
    try {
        fit_cylinder(p.beads);
        FAIL() << "expected InvalidInput";
    } catch (const InvalidInput& e) {
        EXPECT_NE(std::string(e.what()).find("at least 6"), std::string::npos) << e.what();
    }
    EXPECT_THROW(fit_cylinder(BeadList{}), InvalidInput);
}

TEST(CylinderFit, NonFiniteOrNonPositiveInputIsRefused) {
    Geometry g;
    PackingSpec s;
    s.n_inner = 20;
    PackingBuilder pb(g, s);
    Packing p = pb.build();
    p.beads[3].centre_um[1] = std::nan("");
    EXPECT_THROW(fit_cylinder(p.beads), InvalidInput);
    p = pb.build();
    p.beads[2].radius_um = -1;
    EXPECT_THROW(fit_cylinder(p.beads), InvalidInput);
}

// Exact least-squares reference: 8 azimuths x 3 heights, d + r - R alternating
// +delta/-delta around the azimuths. By symmetry the least-squares optimum is the
// true axis and radius, the RMS residual is delta, and the radius's standard
// error is delta * sqrt(N/(N-5)) / sqrt(N) = delta / sqrt(19).
TEST(CylinderFit, SymmetricDesignMatchesTheLeastSquaresOptimumAndItsCovariance) {
    const double R = 2500, r = 250, delta = 2.0;
    const Eigen::Vector3d c(100, -50, 0), u = test::tilted(0.7, 10);
    Eigen::Vector3d e1, e2;
    test::perp_frame(u, e1, e2);
    BeadList beads;
    for (int h = -1; h <= 1; ++h) {
        for (int k = 0; k < 8; ++k) {
            const double a = k * M_PI / 4;
            const double sign = k % 2 == 0 ? 1 : -1;
            Bead b;
            b.id = int(beads.size()) + 1;
            b.radius_um = r;
            b.centre_um = test::av(c + 1500.0 * h * u + (R - r + sign * delta) * (std::cos(a) * e1 + std::sin(a) * e2));
            beads.push_back(b);
        }
    }
    const CylinderFit f = fit_cylinder(beads);
    EXPECT_EQ(f.n_used, 24);
    EXPECT_NEAR(f.radius_um, R, 1e-6);
    EXPECT_LT(angle_between_deg(f.axis_dir, test::av(u)), 1e-7);
    EXPECT_LT(axis_offset_um(f.axis_point_um, f.axis_dir, test::av(c), test::av(u), f.axis_point_um), 1e-6);
    EXPECT_NEAR(f.rms_residual_um, delta, 1e-6);
    EXPECT_NEAR(f.stderr_radius_um, delta / std::sqrt(19.0), 1e-6);
    // The axis point is re-centred to the beads' centroid.
    EXPECT_LT((test::ev(f.axis_point_um) - c).norm(), 1e-6);
}

TEST(ContainerFit, BottomPlaneHoleAndAngleOfAnExactPackingAreRecovered) {
    const Geometry g = tilted_geometry(1.4);
    PackingSpec s;
    s.seed = 7;
    PackingBuilder pb(g, s);
    const Packing p = pb.build();
    const ContainerFitResult r = fit_container(p.beads);
    const Container& c = r.container;
    EXPECT_EQ(c.source, "beads");
    EXPECT_LT(angle_between_deg(c.bottom_normal, test::av(g.normal)), 0.001);
    EXPECT_NEAR((ev(c.bottom_point_um) - g.hole_centre).dot(g.normal), 0.0, 0.01);
    EXPECT_NEAR(*c.axis_bottom_angle_deg, angle_between_deg(test::av(g.axis), test::av(g.normal)), 0.001);
    ASSERT_TRUE(r.hole.fitted) << r.hole.note;
    EXPECT_NEAR(c.hole_radius_um, g.hole_radius, 0.01);
    EXPECT_LT((ev(c.hole_center()) - g.hole_centre).norm(), 0.01);
    EXPECT_EQ(r.hole.n_beads_inside, s.n_tube);
    // The deepest tube bead's bottom is the depth (<= the tube length).
    EXPECT_GT(c.hole_depth_um, 0.0);
    EXPECT_LE(c.hole_depth_um, g.hole_depth + 1e-6);
    // Bottom beads are the ones used for the plane.
    for (std::size_t i = 0; i < p.beads.size(); ++i) {
        if (r.bottom.weights[i] > 0) {
            EXPECT_EQ(p.kind[i], 2) << "bead " << p.beads[i].id;
        }
    }
    EXPECT_EQ(*c.n_beads_used, r.cylinder.n_used);
    EXPECT_GE(*c.stderr_radius_um, 0.0);
}

TEST(ContainerFit, NoisyPackingWithFalseDetectionsKeepsBottomAndHole) {
    const Geometry g = tilted_geometry(1.4);
    PackingSpec s;
    s.seed = 8;
    s.n_bottom = 60;
    PackingBuilder pb(g, s);
    Packing p = pb.build();
    test::add_noise(p, pb);
    test::add_false_detections(p, pb, g, s, 0.02);
    const ContainerFitResult r = fit_container(p.beads);
    const Container& c = r.container;
    EXPECT_LT(angle_between_deg(c.bottom_normal, test::av(g.normal)), 0.1);
    EXPECT_NEAR((ev(c.bottom_point_um) - g.hole_centre).dot(g.normal), 0.0, 2.0);
    EXPECT_NEAR(c.hole_radius_um, g.hole_radius, 10.0);
    EXPECT_LT((ev(c.hole_center()) - g.hole_centre).norm(), 15.0);
}

TEST(ContainerFit, NoTubeBeadsMeansNoHoleUnlessGiven) {
    Geometry g;
    PackingSpec s;
    s.n_tube = 0;
    PackingBuilder pb(g, s);
    const Packing p = pb.build();
    ContainerFitResult r = fit_container(p.beads);
    EXPECT_FALSE(r.hole.fitted);
    EXPECT_EQ(r.container.hole_radius_um, 0.0);
    EXPECT_FALSE(r.container.hole_center_um.has_value());
    // Default centre: where the axis meets the bottom plane.
    EXPECT_LT((ev(r.container.hole_center()) - g.hole_centre).norm(), 0.01);
    ContainerFitOptions o;
    o.hole_radius_um = 750;
    o.hole_depth_um = 1000;
    r = fit_container(p.beads, o);
    EXPECT_EQ(r.container.hole_radius_um, 750);
    EXPECT_EQ(r.container.hole_depth_um, 1000);
}

TEST(ContainerFit, DeterministicForTheSameInput) {
    const Geometry g = tilted_geometry(1.4);
    PackingSpec s;
    PackingBuilder pb(g, s);
    Packing p = pb.build();
    test::add_noise(p, pb);
    const auto a = fit_container(p.beads).container, b = fit_container(p.beads).container;
    EXPECT_EQ(a.radius_um, b.radius_um);
    EXPECT_EQ(a.axis_dir, b.axis_dir);
    EXPECT_EQ(a.bottom_normal, b.bottom_normal);
}

// 2000 beads: the fit's time goes to stdout (benchmarks assert timings, tests don't).
TEST(ContainerFit, TwoThousandBeadsFitAndReportTheirTime) {
    const Geometry g = tilted_geometry(1.4);
    PackingSpec s;
    s.n_wall = 600;
    s.n_inner = 1340;
    s.n_bottom = 55;
    s.n_tube = 5;
    s.height = 20000;
    s.seed = 9;
    PackingBuilder pb(g, s);
    Packing p = pb.build();
    ASSERT_EQ(p.beads.size(), 2000u);
    test::add_noise(p, pb);
    test::add_false_detections(p, pb, g, s, 0.02);
    const auto t0 = std::chrono::steady_clock::now();
    const CylinderFit f = fit_cylinder(p.beads);
    const auto t1 = std::chrono::steady_clock::now();
    const ContainerFitResult r = fit_container(p.beads);
    const auto t2 = std::chrono::steady_clock::now();
    std::printf("[ timing   ] cylinder fit of 2000 beads: %.1f ms, whole container: %.1f ms (%d iterations)\n",
                std::chrono::duration<double, std::milli>(t1 - t0).count(),
                std::chrono::duration<double, std::milli>(t2 - t1).count(), f.iterations);
    const Errors e = errors_of(f, g);
    EXPECT_LT(e.angle_deg, 0.02);
    EXPECT_LT(e.radius_um, 0.5);
    EXPECT_EQ(r.container.radius_um, f.radius_um);
}

}  // namespace
}  // namespace tomodem

namespace tomodem {
namespace {

// The start is a vertical axis through the centroid; tomographs mounted a few
// degrees off still converge to the exact axis.
TEST(CylinderFit, StartsFromAVerticalAxisAndConvergesForTiltsOfSeveralDegrees) {
    for (const double tilt : {3.0, 5.0, 8.0}) {
        const Geometry g = tilted_geometry(tilt);
        PackingSpec s;
        s.seed = 12;
        PackingBuilder pb(g, s);
        Packing p = pb.build();
        test::add_noise(p, pb);
        const CylinderFit f = fit_cylinder(p.beads);
        const Errors e = errors_of(f, g);
        EXPECT_LT(e.angle_deg, 0.02) << "tilt " << tilt;
        EXPECT_LT(e.radius_um, 0.5) << "tilt " << tilt;
    }
}

}  // namespace
}  // namespace tomodem

namespace tomodem {
namespace {

TEST(ContainerFit, ProgressIsReportedAndCancellingStopsTheFit) {
    Geometry g;
    PackingSpec s;
    PackingBuilder pb(g, s);
    const Packing p = pb.build();
    std::vector<double> seen;
    const Progress ok([&](double f, std::string_view) {
        seen.push_back(f);
        return true;
    }, "fit container");
    fit_container(p.beads, {}, ok);
    ASSERT_FALSE(seen.empty());
    EXPECT_EQ(seen.front(), 0.0);
    EXPECT_EQ(seen.back(), 1.0);
    EXPECT_TRUE(std::is_sorted(seen.begin(), seen.end()));
    const Progress cancel([](double f, std::string_view) { return f < 0.4; }, "fit container");
    EXPECT_THROW(fit_container(p.beads, {}, cancel), Cancelled);
}

}  // namespace
}  // namespace tomodem
