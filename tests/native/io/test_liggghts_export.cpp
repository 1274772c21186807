// LIGGGHTS export without LIGGGHTS: the binning error bound against a brute
// force over every pair, the deck's commands, the STL geometry, validation.
// (Runs of the deck in LIGGGHTS are in tests/liggghts/.)
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <regex>
#include <sstream>

#include "tomodem/error.hpp"
#include "tomodem/io.hpp"
#include "tomodem/liggghts.hpp"

using namespace tomodem;
namespace fs = std::filesystem;

namespace {

constexpr double kPi = 3.14159265358979323846;

Scene hourglass_scene(int n, double r_mean, double r_sd, std::uint32_t seed) {
    Scene s;
    s.material = {2500.0, 0.001, 0.0004, 0.95};
    s.container.axis_point_um = {0, 0, 0};
    s.container.axis_dir = {0, 0, 1};
    s.container.radius_um = 3000;
    s.container.bottom_point_um = {0, 0, 0};
    s.container.bottom_normal = {0, 0, 1};
    s.container.hole_radius_um = 1000;
    s.container.hole_depth_um = 1000;
    s.time_step_s = 1e-5;
    s.snapshot_every_s = 0.01;
    s.phases = {{"settle", 0.07, HoleState::Closed}, {"open", 0.23, HoleState::Open}};
    std::mt19937 rng(seed);
    std::normal_distribution<double> radius(r_mean, r_sd);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int i = 0; i < n; ++i) {
        Bead b;
        b.id = 100 + i;
        b.radius_um = std::max(0.5 * r_mean, radius(rng));
        double x, y;
        do {
            x = 2500 * u(rng);
            y = 2500 * u(rng);
        } while (std::hypot(x, y) > 2500);
        b.centre_um = {x, y, 400.0 + 600.0 * i / 10.0};
        s.beads.push_back(b);
    }
    return s;
}

double mass_of(double r_um, double rho) {
    return rho * 4.0 / 3.0 * kPi * std::pow(r_um * 1e-6, 3);
}

// e and t of the exact oscillator with LIGGGHTS' coefficients for this pair.
std::pair<double, double> pair_law(double k, double gamma_rel, double m_eff) {
    const double a = gamma_rel / 2.0;  // gamma_abs = m_eff * gamma_rel
    const double w = std::sqrt(k / m_eff - a * a);
    const double t = kPi / w;
    return {std::exp(-a * t), t};
}

struct BruteForce {
    double e_n = 0, t_n = 0;
};

// Worst e_n, t_n error over every bead pair, bead-wall and bead-frozen pair.
BruteForce brute_force(const Scene& s, const LiggghtsBinning& b) {
    BruteForce w;
    const int T = b.n_types;
    const auto check = [&](int ti, int tj, double m_eff) {
        const std::size_t idx = static_cast<std::size_t>(ti - 1) * T + (tj - 1);
        const auto [e, t] = pair_law(b.k_n[idx], b.gamma_n[idx], m_eff);
        w.e_n = std::max(w.e_n, std::fabs(e / s.material.restitution - 1.0));
        w.t_n = std::max(w.t_n, std::fabs(t / s.material.contact_time_s - 1.0));
    };
    for (std::size_t i = 0; i < s.beads.size(); ++i) {
        const double mi = mass_of(s.beads[i].radius_um, s.material.density_kg_m3);
        const int ti = b.bins[b.bead_bin[i]].type;  // free type (the state after opening too)
        check(ti, b.wall_type, mi);
        for (std::size_t j = i + 1; j < s.beads.size(); ++j) {
            const double mj = mass_of(s.beads[j].radius_um, s.material.density_kg_m3);
            check(ti, b.bins[b.bead_bin[j]].type, mi * mj / (mi + mj));
        }
    }
    return w;
}

std::string slurp(const fs::path& p) {
    std::ifstream in(p);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

std::vector<std::array<double, 3>> stl_vertices(const fs::path& p) {
    std::ifstream in(p);
    std::vector<std::array<double, 3>> v;
    std::string w;
    while (in >> w) {
        if (w == "vertex") {
            std::array<double, 3> x{};
            in >> x[0] >> x[1] >> x[2];
            v.push_back({x[0] * 1e6, x[1] * 1e6, x[2] * 1e6});  // back to um
        }
    }
    return v;
}

fs::path fresh_dir(const std::string& name) {
    const fs::path d = fs::temp_directory_path() / ("tomodem_liggghts_" + name + "_" + std::to_string(::getpid()));
    fs::remove_all(d);
    return d;
}

std::string message_of(const Scene& s) {
    try {
        export_liggghts(s, fresh_dir("bad").string());
    } catch (const InvalidInput& e) {
        return e.what();
    }
    return "";
}

}  // namespace

TEST(LiggghtsBinning, OscillatorErrorVanishesAtTheDesignMassAndFollowsTheLinearisation) {
    const OscillatorError zero = binned_oscillator_error(0.001, 4e-4, 1.0);
    EXPECT_LT(zero.restitution_rel, 1e-12);
    EXPECT_LT(zero.contact_time_rel, 1e-12);
    // d ln e / ln e = -(1 + ln^2 e / pi^2) / 2 * d mu, d t / t = (1 + ln^2 e / pi^2) / 2 * d mu.
    const double L = std::log(0.001), c = 0.5 * (1.0 + L * L / (kPi * kPi));
    const double dmu = 1e-5;
    const OscillatorError o = binned_oscillator_error(0.001, 4e-4, 1.0 + dmu);
    EXPECT_NEAR(o.contact_time_rel, c * dmu, 1e-3 * c * dmu);
    EXPECT_NEAR(o.restitution_rel, -L * c * dmu, 2e-3 * -L * c * dmu);
}

TEST(LiggghtsBinning, EqualRadiiNeedOneTypeAndAreExact) {
    Scene s = hourglass_scene(30, 250, 0, 1);
    const auto b = bin_radii_for_liggghts(s, std::vector<bool>(s.beads.size(), false));
    EXPECT_EQ(b.bins.size(), 1u);
    EXPECT_EQ(b.n_types, 2);  // one bead type + the wall
    EXPECT_TRUE(b.within_tolerance);
    EXPECT_LT(b.max_error_e_n, 1e-12);
    const BruteForce w = brute_force(s, b);
    EXPECT_LT(w.e_n, 1e-9);
    EXPECT_LT(w.t_n, 1e-9);
}

TEST(LiggghtsBinning, EveryPairMeetsTheToleranceWhenTheCapAllows) {
    Scene s = hourglass_scene(200, 275, 27, 2);
    s.material.restitution = 0.3;  // moderate damping: a few tens of types suffice
    LiggghtsExportOptions o;
    o.tolerance_rel = 0.01;
    o.max_radius_bins = 1000;
    const auto b = bin_radii_for_liggghts(s, std::vector<bool>(s.beads.size(), false), o);
    EXPECT_TRUE(b.within_tolerance);
    EXPECT_LT(b.bins.size(), 60u);
    const BruteForce w = brute_force(s, b);
    EXPECT_LE(w.e_n, 0.01 + 1e-12);
    EXPECT_LE(w.t_n, 0.01 + 1e-12);
    EXPECT_LE(w.e_n, b.max_error_e_n + 1e-12);  // the report is an upper bound
    EXPECT_GT(w.e_n, 0.5 * b.max_error_e_n);    // and a tight one
}

TEST(LiggghtsBinning, CappedBinningReportsAnUpperBoundOfTheTrueWorstError) {
    Scene s = hourglass_scene(300, 275, 27, 3);  // e_n = 0.001: demanding
    LiggghtsExportOptions o;
    o.max_radius_bins = 16;
    const auto b = bin_radii_for_liggghts(s, std::vector<bool>(s.beads.size(), false), o);
    EXPECT_EQ(b.bins.size(), 16u);
    EXPECT_FALSE(b.within_tolerance);
    const BruteForce w = brute_force(s, b);
    EXPECT_LE(w.e_n, b.max_error_e_n + 1e-12);
    EXPECT_LE(w.t_n, b.max_error_t_n + 1e-12);
    EXPECT_GT(w.e_n, 0.5 * b.max_error_e_n);
    // More bins, smaller error.
    o.max_radius_bins = 64;
    const auto b64 = bin_radii_for_liggghts(s, std::vector<bool>(s.beads.size(), false), o);
    EXPECT_LT(b64.max_error_e_n, 0.5 * b.max_error_e_n);
}

TEST(LiggghtsBinning, FrozenBeadsHaveTheirOwnTypeActingAsInfiniteMass) {
    Scene s = hourglass_scene(20, 250, 20, 4);
    std::vector<bool> frozen(s.beads.size(), false);
    frozen[3] = frozen[7] = true;
    const auto b = bin_radii_for_liggghts(s, frozen);
    const int T = b.n_types;
    const int tf = b.bead_type[3];
    const int tfree = b.bins[b.bead_bin[3]].type;
    EXPECT_NE(tf, tfree);
    EXPECT_EQ(b.bins[b.bead_bin[3]].frozen_type, tf);
    // Against a frozen bead a free bead's partner is immovable: m_eff = its own mass.
    for (std::size_t i = 0; i < s.beads.size(); ++i) {
        if (frozen[i]) continue;
        const int ti = b.bead_type[i];
        const double mi = mass_of(s.beads[i].radius_um, s.material.density_kg_m3);
        const std::size_t idx = static_cast<std::size_t>(ti - 1) * T + (tf - 1);
        const auto [e, t] = pair_law(b.k_n[idx], b.gamma_n[idx], mi);
        EXPECT_NEAR(e / s.material.restitution, 1.0, b.max_error_e_n + 1e-12);
        EXPECT_NEAR(t / s.material.contact_time_s, 1.0, b.max_error_t_n + 1e-12);
    }
}

TEST(LiggghtsBinning, TangentialCoefficientsAreTwoSeventhsOfTheNormalOnes) {
    Scene s = hourglass_scene(10, 250, 0, 5);
    const auto b = bin_radii_for_liggghts(s, std::vector<bool>(s.beads.size(), false));
    // Default e_t = e_n, t_t = t_n: k_t = 2/7 k_n, gamma_t = 2/7 gamma_n (m_t = 2/7 m_eff).
    EXPECT_NEAR(b.k_t[0] / b.k_n[0], 2.0 / 7.0, 1e-12);
    EXPECT_NEAR(b.gamma_t[0] / b.gamma_n[0], 2.0 / 7.0, 1e-12);
    const double m = mass_of(250, 2500) / 2;
    EXPECT_NEAR(b.k_n[0], m * (kPi * kPi + std::pow(std::log(0.001), 2)) / (4e-4 * 4e-4), 1e-9 * b.k_n[0]);
    EXPECT_NEAR(b.gamma_n[0], -2.0 * std::log(0.001) / 4e-4, 1e-9 * b.gamma_n[0]);
}

TEST(LiggghtsExport, DeckHasThePhasesFreezeShutterAndDumpsInOrder) {
    Scene s = hourglass_scene(40, 250, 15, 6);
    s.beads[0].centre_um = {0, 0, -300};  // in the hole tube: frozen while closed
    s.beads[0].velocity_um_s = {0, 0, -5e4};
    s.beads[1].velocity_um_s = {1e3, 2e3, 3e3};
    const fs::path dir = fresh_dir("deck");
    const LiggghtsExport x = export_liggghts(s, dir.string());
    EXPECT_EQ(x.n_frozen, 1);
    EXPECT_EQ(x.total_steps, 30000);
    EXPECT_EQ(x.snapshot_every_steps, 1000);
    for (const char* f : {"in.liggghts", "beads.data", "README.md", "export.json", "meshes/cylinder.stl",
                          "meshes/bottom.stl", "meshes/tube.stl", "meshes/shutter.stl"}) {
        EXPECT_TRUE(fs::exists(dir / f)) << f;
    }
    EXPECT_TRUE(fs::is_directory(dir / "post"));
    const std::string deck = slurp(dir / "in.liggghts");
    const auto pos = [&](const std::string& what) {
        const auto p = deck.find(what);
        EXPECT_NE(p, std::string::npos) << what;
        return p;
    };
    EXPECT_LT(pos("units si"), pos("read_data beads.data"));
    EXPECT_LT(pos("pair_style gran model hooke/stiffness tangential history tangential_damping on"), pos("run 7000"));
    pos("fix walls all wall/gran model hooke/stiffness tangential history mesh n_meshes 4 meshes cylinder bottom tube "
        "shutter_mesh");
    pos("fix freeze frozen freeze");
    pos("fix integrate mobile nve/sphere");
    pos("dump snapshots all custom 1000 post/snapshots.dump id type radius x y z vx vy vz");
    // Opening: the shutter leaves the wall fix, frozen beads get their free type, all integrate.
    EXPECT_LT(pos("run 7000"), pos("unfix walls"));
    EXPECT_LT(pos("unfix walls"), pos("mesh n_meshes 3 meshes cylinder bottom tube"));
    EXPECT_LT(pos("unfix freeze"), pos("fix integrate all nve/sphere"));
    const auto& bin0 = x.binning.bins[x.binning.bead_bin[0]];
    pos("set type " + std::to_string(bin0.frozen_type) + " type " + std::to_string(bin0.type));
    EXPECT_LT(pos("massflow/mesh mesh drain_mesh count once vec_side -0 -0 -1 delete_atoms yes"), pos("run 23000"));
    EXPECT_LT(pos("run 23000"), pos("write_dump all custom post/open.dump"));
    pos("write_dump all custom post/settle.dump");
    pos("write_dump all custom post/final.dump");
    EXPECT_NE(deck.find("gravity 9.81 vector 0 0 -1"), std::string::npos);

    // The data file: SI units, diameters, frozen bead at rest.
    const std::string data = slurp(dir / "beads.data");
    EXPECT_NE(data.find("40 atoms"), std::string::npos);
    EXPECT_NE(data.find(std::to_string(x.binning.n_types) + " atom types"), std::string::npos);
    std::istringstream in(data.substr(data.find("Atoms")));
    std::string word;
    in >> word;
    long long id;
    int type;
    double d, rho, px, py, pz;
    in >> id >> type >> d >> rho >> px >> py >> pz;
    EXPECT_EQ(id, s.beads[0].id);
    EXPECT_EQ(type, bin0.frozen_type);
    EXPECT_DOUBLE_EQ(d, 2e-6 * s.beads[0].radius_um);
    EXPECT_DOUBLE_EQ(rho, 2500);
    EXPECT_DOUBLE_EQ(pz, -300e-6);
    std::istringstream vin(data.substr(data.find("Velocities")));
    vin >> word;
    double v[6];
    vin >> id;
    for (double& c : v) vin >> c;
    EXPECT_EQ(v[2], 0.0);  // frozen: at rest
    vin >> id;
    for (double& c : v) vin >> c;
    EXPECT_EQ(id, s.beads[1].id);
    EXPECT_DOUBLE_EQ(v[0], 1e-3);
    EXPECT_DOUBLE_EQ(v[2], 3e-3);
    fs::remove_all(dir);
}

TEST(LiggghtsExport, MeshesFollowATiltedContainer) {
    Scene s = hourglass_scene(30, 250, 10, 7);
    const double tilt = 3.0 * kPi / 180.0;
    s.container.axis_dir = {std::sin(tilt), 0, std::cos(tilt)};
    s.container.bottom_normal = {0, std::sin(0.5 * tilt), std::cos(0.5 * tilt)};
    s.container.bottom_point_um = {10, 20, 30};
    for (auto& b : s.beads) b.centre_um[2] += 200;  // clear of the tilted plate
    const fs::path dir = fresh_dir("tilt");
    const LiggghtsExport x = export_liggghts(s, dir.string());
    const Vec3 a = s.container.axis_dir, n = s.container.bottom_normal, pb = s.container.bottom_point_um;
    const Vec3 h = s.container.hole_center();
    const auto dot = [](const Vec3& p, const Vec3& q) { return p[0] * q[0] + p[1] * q[1] + p[2] * q[2]; };
    const auto sub = [](const Vec3& p, const Vec3& q) { return Vec3{p[0] - q[0], p[1] - q[1], p[2] - q[2]}; };
    const auto radial = [&](const Vec3& p, const Vec3& c, const Vec3& d) {
        const Vec3 r = sub(p, c);
        const double along = dot(r, d);
        return std::sqrt(std::max(0.0, dot(r, r) - along * along));
    };
    const auto cyl = stl_vertices(dir / "meshes/cylinder.stl");
    ASSERT_FALSE(cyl.empty());
    double lowest = 1e300;
    for (const auto& p : cyl) {
        EXPECT_NEAR(radial(p, s.container.axis_point_um, a), 3000.0, 1e-4);
        lowest = std::min(lowest, dot(sub(p, pb), n));
    }
    EXPECT_LT(lowest, 0.0);  // the cylinder reaches below the plate everywhere
    for (const auto& p : stl_vertices(dir / "meshes/bottom.stl")) {
        EXPECT_NEAR(dot(sub(p, pb), n), 0.0, 1e-6);
        EXPECT_GE(radial(p, h, n), 1000.0 - 1e-4);  // nothing covers the hole
    }
    for (const auto& p : stl_vertices(dir / "meshes/tube.stl")) {
        EXPECT_NEAR(radial(p, h, n), 1000.0, 1e-4);
        const double z = dot(sub(p, pb), n);
        EXPECT_TRUE(z <= 1e-6 && z >= -1000.0 - 1e-6);
    }
    for (const auto& p : stl_vertices(dir / "meshes/shutter.stl")) {
        EXPECT_NEAR(dot(sub(p, pb), n), -1000.0, 1e-6);
        EXPECT_LE(radial(p, h, n), 1000.0 + 1e-4);
    }
    // Facet sag within 1% of the smallest radius.
    double r_min = 1e300;
    for (const auto& b : s.beads) r_min = std::min(r_min, b.radius_um);
    EXPECT_LE(x.facet_sag_um, 0.01 * r_min);
    fs::remove_all(dir);
}

TEST(LiggghtsExport, RefusesBeadsOutsideTheContainerAndReopenedShutters) {
    Scene s = hourglass_scene(10, 250, 0, 8);
    s.beads[4].centre_um = {2900, 2900, 1000};
    EXPECT_NE(message_of(s).find("bead id 104"), std::string::npos) << message_of(s);
    s = hourglass_scene(10, 250, 0, 8);
    s.beads[2].centre_um = {0, 0, -1200};  // below the shutter
    EXPECT_NE(message_of(s).find("bead id 102: centre lies outside"), std::string::npos) << message_of(s);
    s = hourglass_scene(10, 250, 0, 8);
    s.beads[5].id = s.beads[6].id;
    EXPECT_NE(message_of(s).find("duplicate id"), std::string::npos);
    s = hourglass_scene(10, 250, 0, 8);
    s.phases.push_back({"again", 0.01, HoleState::Closed});
    EXPECT_NE(message_of(s).find("phase 'again'"), std::string::npos) << message_of(s);
    s = hourglass_scene(10, 250, 0, 8);
    s.material.restitution = 1.5;
    EXPECT_NE(message_of(s).find("material.restitution"), std::string::npos) << message_of(s);
    s = hourglass_scene(10, 250, 0, 8);
    s.beads[0].radius_um = -1;
    EXPECT_NE(message_of(s).find("radius"), std::string::npos);
}

TEST(LiggghtsExport, TimeStepOverrideScalesStepsAndSnapshots) {
    Scene s = hourglass_scene(10, 250, 0, 9);
    LiggghtsExportOptions o;
    o.time_step_s = 1e-6;
    const fs::path dir = fresh_dir("dt");
    const LiggghtsExport x = export_liggghts(s, dir.string(), o);
    EXPECT_EQ(x.total_steps, 300000);
    EXPECT_EQ(x.snapshot_every_steps, 10000);
    EXPECT_NE(slurp(dir / "in.liggghts").find("timestep 1e-06"), std::string::npos);
    fs::remove_all(dir);
}
