#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "tomodem/error.hpp"
#include "tomodem/io.hpp"
#include "tomodem/sensitivity.hpp"

using namespace tomodem;

namespace {

// 27 beads on a loose lattice in a small closed hourglass: seconds to run.
Scene small_scene() {
    Scene s;
    s.container.axis_point_um = {0, 0, 0};
    s.container.axis_dir = {0, 0, 1};
    s.container.radius_um = 1500;
    s.container.bottom_point_um = {0, 0, 0};
    s.container.bottom_normal = {0, 0, 1};
    s.container.hole_radius_um = 500;
    s.container.hole_depth_um = 1000;
    std::int64_t id = 1;
    for (int i = -1; i <= 1; ++i)
        for (int j = -1; j <= 1; ++j)
            for (int k = 0; k < 3; ++k) {
                Bead b;
                b.id = id++;
                b.centre_um = {i * 520.0, j * 520.0, 260.0 + k * 520.0};
                b.radius_um = 250;
                s.beads.push_back(b);
            }
    s.phases = {{"settle", 0.004, HoleState::Closed}, {"open", 0.004, HoleState::Open}};
    s.time_step_s = 1e-5;
    s.snapshot_every_s = 0;
    s.seed = 7;
    return s;
}

std::string slurp(const std::string& p) {
    std::ifstream in(p);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

}  // namespace

TEST(Sensitivity, EpsRangeIncludesBothEnds) {
    const auto e = parse_eps_range("10:100:5");
    ASSERT_EQ(e.size(), 19u);
    EXPECT_EQ(e.front(), 10);
    EXPECT_EQ(e.back(), 100);
    EXPECT_EQ(parse_eps_range("10:22:5").back(), 22);
    EXPECT_EQ(parse_eps_range("5,7").size(), 2u);
    EXPECT_THROW(parse_eps_range("10:5:1"), InvalidInput);
    EXPECT_THROW(parse_eps_range("0,5"), InvalidInput);
    EXPECT_THROW(parse_eps_range("a:b:c"), InvalidInput);
}

TEST(Sensitivity, SeedsDifferPerRunAndRepeat) {
    EXPECT_EQ(sensitivity_seed(1, PerturbationType::I, 10, 0), sensitivity_seed(1, PerturbationType::I, 10, 0));
    EXPECT_NE(sensitivity_seed(1, PerturbationType::I, 10, 0), sensitivity_seed(1, PerturbationType::I, 10, 1));
    EXPECT_NE(sensitivity_seed(1, PerturbationType::I, 10, 0), sensitivity_seed(1, PerturbationType::II, 10, 0));
    EXPECT_NE(sensitivity_seed(1, PerturbationType::I, 10, 0), sensitivity_seed(1, PerturbationType::I, 15, 0));
}

TEST(Sensitivity, SweepWritesOneRowPerRunResumesAndIsThreadIndependent) {
    const auto dir = (std::filesystem::temp_directory_path() / "tomodem_sens_test").string();
    std::filesystem::remove_all(dir);
    const Scene scene = small_scene();
    SensitivityPlan plan;
    plan.types = {PerturbationType::I, PerturbationType::III};
    plan.eps_um = {10, 40};
    plan.replicates = 1;
    SensitivityOptions two;
    two.workers = 2;
    const auto first = run_sensitivity(scene, plan, dir, two);
    ASSERT_EQ(first.runs.size(), 4u);
    EXPECT_EQ(first.runs_executed, 4);
    const std::string bytes = slurp(dir + "/runs.csv");
    EXPECT_EQ(bytes.substr(0, bytes.find('\n')), "type,eps_um,replicate,eta_settle_um,eta_final_um,energy_J,jammed,discharged,redraws");
    EXPECT_EQ(std::count(bytes.begin(), bytes.end(), '\n'), 5);
    for (const auto& r : first.runs) {
        EXPECT_GT(r.eta_final_um, 0.0);
        EXPECT_TRUE(std::isfinite(r.energy_J));
    }
    // Larger radius noise stores more energy than small noise (type I).
    EXPECT_GT(first.runs[1].energy_J, first.runs[0].energy_J);
    for (const char* f : {"eta_final.png", "eta_settle.png", "energy.png", "reference_final.csv", "sweep.json"}) {
        EXPECT_TRUE(std::filesystem::exists(dir + "/" + f)) << f;
    }

    // A killed sweep: the last row lost and the one before torn mid-line.
    std::string cut = bytes.substr(0, bytes.rfind('\n', bytes.size() - 2) + 1);
    cut = cut.substr(0, cut.size() - 6);
    { std::ofstream(dir + "/runs.csv", std::ios::trunc) << cut; }
    SensitivityOptions one;
    one.workers = 1;
    const auto resumed = run_sensitivity(scene, plan, dir, one);
    EXPECT_EQ(resumed.runs_executed, 2);
    EXPECT_EQ(slurp(dir + "/runs.csv"), bytes);  // same bytes, one worker or two

    // Another scene cannot be mixed into this sweep.
    Scene other = scene;
    other.beads[0].radius_um = 251;
    EXPECT_THROW(run_sensitivity(other, plan, dir, one), InvalidInput);
    if (!std::getenv("TOMODEM_KEEP_TEST_OUTPUT")) std::filesystem::remove_all(dir);
}

TEST(Sensitivity, BadPlansAreRefused) {
    SensitivityPlan plan;
    plan.eps_um = {};
    EXPECT_THROW(run_sensitivity(small_scene(), plan, "/tmp/tomodem_sens_bad", {}), InvalidInput);
    plan.eps_um = {10};
    plan.replicates = 0;
    EXPECT_THROW(run_sensitivity(small_scene(), plan, "/tmp/tomodem_sens_bad", {}), InvalidInput);
}
