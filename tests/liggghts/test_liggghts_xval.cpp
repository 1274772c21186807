// Cross-validation of TomoDEM's engine (tomodem/dem.hpp) against LIGGGHTS 3.8
// on the exported deck, at a step where LIGGGHTS resolves the contact:
//  - closed forms: a head-on collision (TomoDEM integrates the normal law
//    exactly; LIGGGHTS converges to it as dt -> 0) and resting overlaps;
//  - a small hourglass: the same outcome (jammed or not, discharged count) and
//    close displacements (eta = sqrt(sum |dx|^2) over beads paired by id).
// Numbers go to stdout and docs/validation-liggghts.md.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "liggghts_run.hpp"
#include "tomodem/dem.hpp"
#include "tomodem/liggghts.hpp"

using namespace tomodem;
using namespace tomodem::testing;

namespace {

constexpr double kPi = 3.14159265358979323846;

double eta_um(const BeadList& a, const BeadList& b, int* paired = nullptr) {
    std::map<std::int64_t, const Bead*> by_id;
    for (const Bead& x : a) by_id[x.id] = &x;
    double sum = 0;
    int n = 0;
    for (const Bead& y : b) {
        const auto it = by_id.find(y.id);
        if (it == by_id.end()) continue;
        ++n;
        for (int k = 0; k < 3; ++k) sum += std::pow(it->second->centre_um[k] - y.centre_um[k], 2);
    }
    if (paired) *paired = n;
    return std::sqrt(sum);
}

std::vector<double> displacements(const BeadList& from, const BeadList& to) {
    std::map<std::int64_t, const Bead*> by_id;
    for (const Bead& x : from) by_id[x.id] = &x;
    std::vector<double> d;
    for (const Bead& y : to) {
        const auto it = by_id.find(y.id);
        if (it == by_id.end()) continue;
        double s = 0;
        for (int k = 0; k < 3; ++k) s += std::pow(it->second->centre_um[k] - y.centre_um[k], 2);
        d.push_back(std::sqrt(s));
    }
    std::sort(d.begin(), d.end());
    return d;
}

double quantile(const std::vector<double>& v, double q) {
    if (v.empty()) return NAN;
    return v[std::min(v.size() - 1, static_cast<std::size_t>(q * (v.size() - 1) + 0.5))];
}

}  // namespace

TEST(LiggghtsCrossValidation, RestingOverlapsAgreeBetweenTheEngines) {
    Scene s;
    s.material = {2500.0, 0.001, 4e-4, 0.5};
    s.container = paper_container(0.0);
    s.time_step_s = 1e-6;
    s.snapshot_every_s = 0;
    Bead a, b, c;
    a.id = 1, b.id = 2, c.id = 3;
    a.radius_um = 250, b.radius_um = c.radius_um = 300;
    a.centre_um = {-1500, 0, 251};
    b.centre_um = {1200, 0, 301};
    c.centre_um = {1200, 0, 902};
    s.beads = {a, b, c};
    s.phases = {{"rest", 0.02, HoleState::Open}};
    const SimulationResult t = simulate(s);
    const auto dir = fresh_dir("xrest");
    export_liggghts(s, dir.string());
    ASSERT_EQ(run_liggghts(dir, 1), "");
    const BeadList l = read_liggghts_dump((dir / "post/final.dump").string()).beads;
    std::filesystem::remove_all(dir);
    ASSERT_EQ(t.beads.size(), 3u);
    ASSERT_EQ(l.size(), 3u);
    const double K = (kPi * kPi + std::pow(std::log(0.001), 2)) / (4e-4 * 4e-4);
    const double d1 = 9.81 / K * 1e6;
    for (int i = 0; i < 3; ++i) {
        std::printf("bead %d: z TomoDEM %.9f um, LIGGGHTS %.9f um\n", i + 1, t.beads[i].centre_um[2],
                    l[i].centre_um[2]);
    }
    const double tom_plate = 250 - t.beads[0].centre_um[2], lig_plate = 250 - l[0].centre_um[2];
    const double tom_between = 600 - (t.beads[2].centre_um[2] - t.beads[1].centre_um[2]);
    const double lig_between = 600 - (l[2].centre_um[2] - l[1].centre_um[2]);
    std::printf("overlap on the plate: TomoDEM %.6g um, LIGGGHTS %.6g um, m g / k_n %.6g um\n", tom_plate, lig_plate,
                d1);
    std::printf("overlap in the column: TomoDEM %.6g um, LIGGGHTS %.6g um, 2 m g / k_n %.6g um\n", tom_between,
                lig_between, 2 * d1);
    EXPECT_NEAR(tom_plate / d1, 1.0, 1e-3);
    EXPECT_NEAR(lig_plate / d1, 1.0, 1e-3);
    EXPECT_NEAR(tom_between / lig_between, 1.0, 1e-3);
}

TEST(LiggghtsCrossValidation, HeadOnCollisionRestitutionAgreesAsLiggghtsStepShrinks) {
    Scene s;
    s.material = {2500.0, 0.001, 4e-4, 0.5};
    s.container = paper_container(0.0);
    s.container.radius_um = 20000;
    s.gravity_m_s2 = {0, 0, 0};
    Bead a, b;
    a.id = 1, b.id = 2;
    a.radius_um = b.radius_um = 250;
    a.centre_um = {-275, 0, 5000};
    b.centre_um = {275, 0, 5000};
    a.velocity_um_s = {1e5, 0, 0};
    b.velocity_um_s = {-1e5, 0, 0};
    s.beads = {a, b};
    s.phases = {{"collide", 0.0012, HoleState::Open}};
    s.snapshot_every_s = 0;
    const auto e_of = [](const BeadList& f) { return (f[1].velocity_um_s[0] - f[0].velocity_um_s[0]) / 2e5; };
    for (const double dt : {1e-5, 1e-6, 1e-7}) {
        s.time_step_s = dt;
        SimulationOptions opt;
        opt.allow_large_time_step = true;
        const double e_tom = e_of(simulate(s, opt).beads);
        const auto dir = fresh_dir("xcol");
        export_liggghts(s, dir.string());
        ASSERT_EQ(run_liggghts(dir, 1), "");
        const double e_lig = e_of(read_liggghts_dump((dir / "post/final.dump").string()).beads);
        std::filesystem::remove_all(dir);
        std::printf("dt %g s: restitution TomoDEM %.6g, LIGGGHTS %.6g (requested 0.001)\n", dt, e_tom, e_lig);
        // TomoDEM integrates the normal law exactly over a step: e holds at every dt.
        EXPECT_NEAR(e_tom / 0.001, 1.0, 0.01) << "dt " << dt;
        if (dt <= 1e-7) {
            EXPECT_NEAR(e_lig / e_tom, 1.0, 0.05);
        }
    }
}

namespace {

// The same small hourglass in both engines at dt = 1 us (LIGGGHTS resolves the
// contact there: e_n -32 %, t_n +3.6 %, both immaterial for a packing).
struct HourglassComparison {
    int n = 0;
    std::vector<std::pair<double, int>> tom_count, lig_count;  // (time, beads left) at 10 ms snapshots
};

// Time of the last discharge seen at the snapshots (0 if none).
double last_discharge_s(const std::vector<std::pair<double, int>>& count) {
    double t = 0;
    for (std::size_t i = 1; i < count.size(); ++i) {
        if (count[i].second < count[i - 1].second) t = count[i].first;
    }
    return t;
}

HourglassComparison compare_hourglass(double hole_radius_um, std::uint32_t seed, const std::string& name) {
    const double dt = 1e-6;
    const Scene s = small_hourglass(80, seed, dt, 0.03, 0.08, hole_radius_um);
    SimulationOptions opt;
    std::vector<std::pair<double, int>> tom_count;  // (time, beads present) per snapshot
    opt.observer.on_snapshot = [&](const SimulationSnapshot& snap) {
        tom_count.emplace_back(snap.time_s, static_cast<int>(snap.beads->size()));
    };
    const SimulationResult tom = simulate(s, opt);
    const auto dir = fresh_dir(name);
    const LiggghtsExport x = export_liggghts(s, dir.string());
    const std::string err = run_liggghts(dir, 1);
    EXPECT_EQ(err, "");
    if (!err.empty()) return {};
    const BeadList lig_settle = read_liggghts_dump((dir / "post/settle.dump").string()).beads;
    const BeadList lig_final = read_liggghts_dump((dir / "post/final.dump").string()).beads;
    // LIGGGHTS' jammed as TomoDEM's (CONTRACT.md): over the last 20 ms no bead
    // left and none moved faster than 1 mm/s (seen at the 10 ms snapshots).
    const auto snaps = (dir / "post/snapshots.dump").string();
    const std::int64_t last = x.total_steps, before = last - std::llround(0.02 / dt);
    std::vector<std::pair<double, int>> lig_count;
    double lig_max_speed = 0;
    for (std::int64_t ts = 0; ts <= last; ts += x.snapshot_every_steps) {
        const BeadList b = read_liggghts_dump(snaps, ts).beads;
        lig_count.emplace_back(ts * dt, static_cast<int>(b.size()));
        if (ts < before) continue;
        for (const Bead& q : b) {
            lig_max_speed =
                std::max(lig_max_speed, std::hypot(q.velocity_um_s[0], q.velocity_um_s[1], q.velocity_um_s[2]) * 1e-6);
        }
    }
    const int lig_before = lig_count.at(static_cast<std::size_t>(before / x.snapshot_every_steps)).second;
    const bool lig_jammed = lig_before == static_cast<int>(lig_final.size()) && lig_max_speed < 1e-3;
    std::filesystem::remove_all(dir);

    const int n = static_cast<int>(s.beads.size());
    const int tom_discharged = static_cast<int>(tom.discharged_ids.size());
    const int lig_discharged = n - static_cast<int>(lig_final.size());
    const BeadList& tom_settle = tom.phases.at(0).beads;
    int paired_settle = 0, paired_final = 0;
    const double eta_settle = eta_um(tom_settle, lig_settle, &paired_settle);
    const double eta_final = eta_um(tom.beads, lig_final, &paired_final);
    const double fall = eta_um(s.beads, tom_settle);
    const auto d_tom = displacements(s.beads, tom_settle), d_lig = displacements(s.beads, lig_settle);
    std::printf(
        "hourglass (hole radius %g um), %d beads, dt %g s, %d LIGGGHTS types (worst e_n %.3g %%, t_n %.3g %%)\n",
        hole_radius_um, n, dt, x.binning.n_types, 100 * x.binning.max_error_e_n, 100 * x.binning.max_error_t_n);
    std::printf(
        "  jammed: TomoDEM %d, LIGGGHTS %d (max speed over the last 20 ms %.3g m/s); discharged: TomoDEM %d, LIGGGHTS "
        "%d\n",
        tom.jammed, lig_jammed, lig_max_speed, tom_discharged, lig_discharged);
    std::printf("  beads left at 10 ms snapshots (t, TomoDEM, LIGGGHTS):");
    for (std::size_t i = 0; i < lig_count.size() && i < tom_count.size(); ++i) {
        std::printf(" (%.2f %d %d)", lig_count[i].first, tom_count[i].second, lig_count[i].second);
    }
    std::printf("\n  settle displacement median/90%%: TomoDEM %.1f/%.1f um, LIGGGHTS %.1f/%.1f um\n",
                quantile(d_tom, 0.5), quantile(d_tom, 0.9), quantile(d_lig, 0.5), quantile(d_lig, 0.9));
    std::printf(
        "  eta between engines: after settling %.1f um (%d beads; eta of the fall %.1f um), final %.1f um (%d beads)\n",
        eta_settle, paired_settle, fall, eta_final, paired_final);
    EXPECT_EQ(tom.jammed, lig_jammed);
    // A discharge count is one realisation of a chaotic flow: within twice its
    // Poisson spread (plus 2) of each other.
    const double mean = 0.5 * (tom_discharged + lig_discharged);
    EXPECT_NEAR(tom_discharged, lig_discharged, 2.0 * std::sqrt(mean) + 2.0);
    // Nothing leaves before the hole opens, in both.
    for (std::size_t i = 0; i < lig_count.size() && i < tom_count.size(); ++i) {
        if (lig_count[i].first < 0.03 - 1e-9) {
            EXPECT_EQ(tom_count[i].second, n);
            EXPECT_EQ(lig_count[i].second, n);
        }
    }
    // Settling (hole closed) is nearly deterministic: the engines' bead-by-bead
    // difference is small next to how far the beads fell.
    EXPECT_NEAR(quantile(d_tom, 0.5) / quantile(d_lig, 0.5), 1.0, 0.15);
    EXPECT_LT(eta_settle, 0.2 * fall);
    return {n, tom_count, lig_count};
}

}  // namespace

TEST(LiggghtsCrossValidation, FlowingHourglassHasTheSameOutcomeInBothEngines) {
    compare_hourglass(1000.0, 11, "xflow");
}

TEST(LiggghtsCrossValidation, NarrowHourglassArchesInBothEngines) {
    // A hole of 2.2 bead diameters: an arch stops the discharge in both
    // engines within a few beads (the contract's jammed also asks every bead
    // below 1 mm/s, which 80 ms of open hole do not reach here).
    const HourglassComparison c = compare_hourglass(600.0, 12, "xjam");
    ASSERT_FALSE(c.tom_count.empty());
    ASSERT_FALSE(c.lig_count.empty());
    const double end = c.lig_count.back().first;
    EXPECT_LE(last_discharge_s(c.tom_count), end - 0.02 + 1e-9);
    EXPECT_LE(last_discharge_s(c.lig_count), end - 0.02 + 1e-9);
    EXPECT_LT(c.n - c.tom_count.back().second, 10);
    EXPECT_LT(c.n - c.lig_count.back().second, 10);
}
