// scene.json reading and writing, the Table II presets, and the files of
// simulate_to_directory (CONTRACT.md): names, keys, formats, and the same
// bytes with one and two threads.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "dem_test_util.hpp"
#include "tomodem/dem_output.hpp"
#include "tomodem/dem_presets.hpp"
#include "tomodem/error.hpp"
#include "tomodem/io.hpp"

using namespace tomodem;
using namespace tomodem::test;
namespace fs = std::filesystem;

namespace {

// A folder of the running test's own: ctest runs each test in its own
// process, two at a time, and tests of one fixture sharing a folder removed
// each other's files (SceneFiles.* failed at random under ctest -j2).
fs::path scratch(const std::string& name) {
    const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
    const std::string test = info ? std::string(info->test_suite_name()) + "." + info->name() : "none";
    const fs::path p = fs::path(TOMODEM_BINARY_DIR) / "test_dem_scratch" / test / name;
    fs::remove_all(p);
    fs::create_directories(p);
    return p;
}

std::string slurp(const fs::path& p) {
    std::ifstream f(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(f), {});
}

void put(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

const char* kScene = R"({
  "beads_csv": "beads.csv",
  "container_json": "sub/container.json",
  "material": {"density_kg_m3": 2500, "restitution": 0.0011, "contact_time_s": 0.0007, "friction": 0.95},
  "gravity_m_s2": [0, 0, -9.81],
  "time_step_s": 1e-5,
  "phases": [
    {"name": "settle", "duration_s": 0.07, "hole": "closed"},
    {"name": "open",   "duration_s": 0.23, "hole": "open"}
  ],
  "snapshot_every_s": 0.01,
  "seed": 1,
  "written_by": "another tool"
})";

std::string read_error(const fs::path& p) {
    try {
        read_scene_json(p.string());
    } catch (const Error& e) {  // InvalidInput, or IoError for a missing file
        return e.what();
    }
    return "";
}

class SceneFiles : public ::testing::Test {
protected:
    void SetUp() override {
        dir = scratch("scene");
        fs::create_directories(dir / "sub");
        Scene s = hourglass(30, 1000, 0.01, 0.01);
        write_beads_csv((dir / "beads.csv").string(), s.beads);
        write_container_json((dir / "sub" / "container.json").string(), s.container);
        put(dir / "scene.json", kScene);
        beads = s.beads;
    }
    fs::path dir;
    BeadList beads;
};

TEST_F(SceneFiles, ReadsTheContractExampleWithPathsRelativeToTheScene) {
    const Scene s = read_scene_json((dir / "scene.json").string());
    EXPECT_EQ(s.beads.size(), beads.size());
    EXPECT_EQ(s.beads_csv, "beads.csv");
    EXPECT_EQ(s.container_json, "sub/container.json");
    EXPECT_DOUBLE_EQ(s.container.radius_um, 3000);
    EXPECT_DOUBLE_EQ(s.material.restitution, 0.0011);
    EXPECT_DOUBLE_EQ(s.material.contact_time_s, 0.0007);
    EXPECT_LT(s.material.tangential_restitution, 0);  // default
    ASSERT_EQ(s.phases.size(), 2u);
    EXPECT_EQ(s.phases[0].hole, HoleState::Closed);
    EXPECT_EQ(s.phases[1].name, "open");
    EXPECT_DOUBLE_EQ(s.phases[1].duration_s, 0.23);
    EXPECT_EQ(s.seed, 1u);
}

TEST_F(SceneFiles, WriteThenReadGivesTheSameScene) {
    Scene s = read_scene_json((dir / "scene.json").string());
    s.container_json.clear();  // inline this time
    s.material.tangential_restitution = 0.5;
    s.allow_large_time_step = true;
    write_scene_json((dir / "again.json").string(), s);
    const Scene t = read_scene_json((dir / "again.json").string());
    EXPECT_TRUE(t.container_json.empty());
    EXPECT_EQ(format_container_json(t.container), format_container_json(s.container));
    EXPECT_DOUBLE_EQ(t.material.tangential_restitution, 0.5);
    EXPECT_TRUE(t.allow_large_time_step);
    EXPECT_EQ(format_beads_csv(t.beads), format_beads_csv(s.beads));
    EXPECT_EQ(t.phases.size(), s.phases.size());
}

TEST_F(SceneFiles, BadKeysAreNamed) {
    std::string text = kScene;
    auto with = [&](const std::string& from, const std::string& to) {
        std::string t = text;
        t.replace(t.find(from), from.size(), to);
        put(dir / "bad.json", t);
        return read_error(dir / "bad.json");
    };
    EXPECT_NE(with("\"duration_s\": 0.23", "\"duration_s\": 0").find("phases[1]: key \"duration_s\" of phase 'open' must be positive"),
              std::string::npos);
    EXPECT_NE(with("\"hole\": \"open\"", "\"hole\": \"ajar\"").find("phases[1]: key \"hole\" must be \"closed\" or \"open\""),
              std::string::npos);
    EXPECT_NE(with("\"friction\"", "\"frction\"").find("unknown key \"frction\""), std::string::npos);
    EXPECT_NE(with("\"time_step_s\": 1e-5,", "").find("missing key \"time_step_s\""), std::string::npos);
    EXPECT_NE(with("\"restitution\": 0.0011", "\"restitution\": 1.5").find("restitution"), std::string::npos);
    EXPECT_NE(with("sub/container.json", "nowhere.json").find("nowhere.json"), std::string::npos);
}

TEST(Presets, TableTwoValues) {
    const ScenePreset& p = scene_preset("S4_5");
    EXPECT_EQ(p.n_beads, 1105);
    EXPECT_DOUBLE_EQ(p.hole_radius_um, 1000);
    EXPECT_DOUBLE_EQ(p.restitution, 0.001);
    EXPECT_DOUBLE_EQ(p.contact_time_s, 4e-4);
    EXPECT_DOUBLE_EQ(scene_preset("S4b_3_b").friction, 1.35);
    EXPECT_DOUBLE_EQ(scene_preset("S3_1").hole_radius_um, 750);
    EXPECT_EQ(scene_presets().size(), 10u);
    EXPECT_THROW(scene_preset("S9"), InvalidInput);
    Container c = hourglass(1, 1000, 1, 1).container;
    c.hole_depth_um = 0;
    const Scene s = preset_scene({}, c, p);
    EXPECT_DOUBLE_EQ(s.time_step_s, 1e-5);
    EXPECT_DOUBLE_EQ(s.container.hole_depth_um, 1000);
    ASSERT_EQ(s.phases.size(), 2u);
    EXPECT_DOUBLE_EQ(s.phases[0].duration_s + s.phases[1].duration_s, 0.3);
}

TEST(Outputs, SimulationWritesTheContractFilesIdenticallyWithOneAndTwoThreads) {
    Scene s = hourglass(120, 1000, 0.01, 0.02, 9);
    s.snapshot_every_s = 0.01;
    s.time_step_s = 2e-5;  // few steps: two threads on a busy machine pay for every barrier
    std::map<std::string, std::string> files[2];
    for (int t = 1; t <= 2; ++t) {
        const fs::path dir = scratch("out" + std::to_string(t));
        SimulationOptions opt;
        opt.threads = t;
        opt.parallel_min_contacts = 0;
        opt.tune_threads = false;
        const SimulationResult r = simulate_to_directory(s, dir.string(), opt);
        for (const auto& e : fs::recursive_directory_iterator(dir)) {
            if (e.is_regular_file()) files[t - 1][fs::relative(e.path(), dir).string()] = slurp(e.path());
        }
        EXPECT_EQ(r.steps, 1500);
    }
    for (const char* name : {"final.csv", "settle.csv", "open.csv", "summary.json", "energy.csv",
                             "snapshots/snapshot_000000.vtk", "snapshots/snapshot_000003.vtk"}) {
        EXPECT_TRUE(files[0].count(name)) << name;
    }
    EXPECT_EQ(files[0].size(), 9u);  // 4 snapshots at 0, 10, 20, 30 ms
    for (const auto& [name, bytes] : files[0]) {
        if (name == "summary.json") continue;
        EXPECT_EQ(bytes, files[1][name]) << name;
    }
    // summary.json: the contract's keys; equal but for timing.
    nlohmann::json a = nlohmann::json::parse(files[0]["summary.json"]), b = nlohmann::json::parse(files[1]["summary.json"]);
    for (const char* key : {"jammed", "discharged", "steps", "simulated_s", "wall_s", "kinetic_energy_J", "max_overlap_rel",
                            "initial_max_overlap_rel", "phases"}) {
        EXPECT_TRUE(a.contains(key)) << key;
    }
    EXPECT_EQ(a["phases"][0]["name"], "settle");
    EXPECT_TRUE(a["phases"][1].contains("max_displacement_um"));
    for (auto* j : {&a, &b}) j->erase("wall_s"), j->erase("particle_steps_per_s");
    EXPECT_EQ(a, b);
    // Bead files keep ids and carry velocities; the closed phase marks fixed beads.
    const BeadList settle = parse_beads_csv(files[0]["settle.csv"], "settle.csv");
    ASSERT_EQ(settle.size(), s.beads.size());
    int fixed = 0;
    for (std::size_t k = 0; k < settle.size(); ++k) {
        EXPECT_EQ(settle[k].id, s.beads[k].id);
        fixed += settle[k].fixed;
    }
    EXPECT_GT(fixed, 0);
    EXPECT_EQ(files[0]["settle.csv"].substr(0, files[0]["settle.csv"].find('\n')),
              "id,x_um,y_um,z_um,r_um,status,vx_um_s,vy_um_s,vz_um_s,wx_rad_s,wy_rad_s,wz_rad_s,fixed");
    EXPECT_EQ(files[0]["energy.csv"].rfind("time_s,kinetic_J,elastic_J,dissipated_J,potential_J\n", 0), 0u);
    const std::string& vtk = files[0]["snapshots/snapshot_000000.vtk"];
    EXPECT_EQ(vtk.rfind("# vtk DataFile Version 3.0\n", 0), 0u);
    EXPECT_NE(vtk.find("POINTS 120 double"), std::string::npos);
    EXPECT_NE(vtk.find("SCALARS radius_um double 1"), std::string::npos);
    EXPECT_NE(vtk.find("SCALARS id long 1"), std::string::npos);
}

}  // namespace
