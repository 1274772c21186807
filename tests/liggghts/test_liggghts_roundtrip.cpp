// Export -> LIGGGHTS (1 and 2 MPI ranks) -> import on a small hourglass: the
// deck runs unmodified, frozen beads stay put while the hole is closed, beads
// drain through the opened hole and are deleted below the shutter level, the
// final state reads back with the ids kept and every bead inside the
// container, and the two decompositions agree on the outcome.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <set>

#include "liggghts_run.hpp"
#include "tomodem/io.hpp"
#include "tomodem/liggghts.hpp"

using namespace tomodem;
using namespace tomodem::testing;

namespace {

struct Outcome {
    LiggghtsDumpFrame settle, final;
    int discharged = 0;
};

Outcome run(const Scene& s, int ranks, const std::string& name) {
    const auto dir = fresh_dir(name);
    export_liggghts(s, dir.string());
    const std::string err = run_liggghts(dir, ranks);
    EXPECT_EQ(err, "");
    Outcome o;
    if (!err.empty()) return o;
    o.settle = read_liggghts_dump((dir / "post/settle.dump").string());
    o.final = read_liggghts_dump((dir / "post/final.dump").string());
    o.discharged = static_cast<int>(s.beads.size() - o.final.beads.size());
    // Import through the CSV of the contract, as `import-liggghts` does.
    write_beads_csv((dir / "final.csv").string(), o.final.beads);
    const BeadList back = read_beads_csv((dir / "final.csv").string());
    EXPECT_EQ(back.size(), o.final.beads.size());
    std::filesystem::remove_all(dir);
    return o;
}

double eta_um(const BeadList& a, const BeadList& b) {
    std::map<std::int64_t, const Bead*> by_id;
    for (const Bead& x : a) by_id[x.id] = &x;
    double sum = 0;
    for (const Bead& y : b) {
        const auto it = by_id.find(y.id);
        if (it == by_id.end()) continue;
        for (int k = 0; k < 3; ++k) sum += std::pow(it->second->centre_um[k] - y.centre_um[k], 2);
    }
    return std::sqrt(sum);
}

}  // namespace

TEST(LiggghtsRoundTrip, HourglassDrainsAndReadsBackOnOneAndTwoRanks) {
    const Scene s = small_hourglass(80, 11, 1e-5, 0.03, 0.08);
    const Outcome one = run(s, 1, "rt1");
    const Outcome two = run(s, 2, "rt2");
    ASSERT_FALSE(one.final.beads.empty());
    ASSERT_FALSE(two.final.beads.empty());
    std::printf(
        "discharged: %d (1 rank), %d (2 ranks) of %zu; eta(1 vs 2 ranks) after settling %.3g um, final %.3g um\n",
        one.discharged, two.discharged, s.beads.size(), eta_um(one.settle.beads, two.settle.beads),
        eta_um(one.final.beads, two.final.beads));

    std::map<std::int64_t, Bead> initial;
    for (const Bead& b : s.beads) initial[b.id] = b;
    for (const Outcome* o : {&one, &two}) {
        // Nothing leaves while the hole is closed; the tube's beads did not move.
        EXPECT_EQ(o->settle.beads.size(), s.beads.size());
        for (const Bead& b : o->settle.beads) {
            const Bead& b0 = initial.at(b.id);
            if (b0.centre_um[2] < 0) {
                for (int k = 0; k < 3; ++k) EXPECT_EQ(b.centre_um[k], b0.centre_um[k]) << "frozen bead " << b.id;
            } else {
                EXPECT_LT(b.centre_um[2], b0.centre_um[2]) << "bead " << b.id << " did not settle";
            }
        }
        // The hole (2 mm, 3.6 bead diameters) lets beads out; every bead left
        // is in the container, above the shutter level; ids and radii kept.
        EXPECT_GT(o->discharged, 3);
        std::set<std::int64_t> ids;
        for (const Bead& b : o->final.beads) {
            ASSERT_TRUE(initial.count(b.id)) << b.id;
            EXPECT_TRUE(ids.insert(b.id).second);
            EXPECT_NEAR(b.radius_um, initial.at(b.id).radius_um, 1e-9 * b.radius_um);
            const double rho = std::hypot(b.centre_um[0], b.centre_um[1]);
            if (b.centre_um[2] >= 0) {
                EXPECT_LE(rho, 3000 - b.radius_um + 0.02 * b.radius_um) << b.id;
            } else {
                EXPECT_LE(rho, 1000 - b.radius_um + 0.02 * b.radius_um) << b.id;
                EXPECT_GT(b.centre_um[2], -1000.0) << b.id;
            }
        }
    }
    // Domain decomposition changes the order of floating-point sums only, but
    // a draining granular flow amplifies it: the outcomes agree within a few beads.
    EXPECT_NEAR(one.discharged, two.discharged, 0.1 * s.beads.size());
}
