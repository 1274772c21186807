// Pairing and comparison of bead lists (issue 7, item 1; CONTRACT.md "compare output").
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <nlohmann/json.hpp>
#include <random>

#include "tomodem/compare.hpp"
#include "tomodem/error.hpp"

namespace tomodem {
namespace {

Bead bead(std::int64_t id, double x, double y, double z, double r) {
    Bead b;
    b.id = id;
    b.centre_um = {x, y, z};
    b.radius_um = r;
    return b;
}

// A loose random packing of n beads (non-overlapping, mean radius 275 um).
BeadList random_beads(std::size_t n, unsigned seed, double box = 6000) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0, box);
    std::normal_distribution<double> rad(275, 27);
    BeadList out;
    while (out.size() < n) {
        const Bead b = bead(std::int64_t(out.size()) + 1, u(rng), u(rng), u(rng) * 3, std::clamp(rad(rng), 190.0, 360.0));
        bool ok = true;
        for (const auto& o : out) {
            const double dx = o.centre_um[0] - b.centre_um[0], dy = o.centre_um[1] - b.centre_um[1],
                         dz = o.centre_um[2] - b.centre_um[2];
            if (dx * dx + dy * dy + dz * dz < std::pow(o.radius_um + b.radius_um, 2)) {
                ok = false;
                break;
            }
        }
        if (ok) out.push_back(b);
    }
    return out;
}

TEST(Compare, AListComparedWithItselfPairsEveryBeadWithZeroEta) {
    const BeadList a = random_beads(300, 1);
    for (const PairMode m : {PairMode::Position, PairMode::Id}) {
        CompareOptions o;
        o.mode = m;
        const CompareResult r = compare_beads(a, a, o);
        EXPECT_EQ(r.matched, a.size());
        EXPECT_EQ(r.unmatched_reference, 0u);
        EXPECT_EQ(r.unmatched_other, 0u);
        EXPECT_EQ(r.eta_um, 0.0);
        for (const auto& p : r.pairs) EXPECT_EQ(p.id_ref, p.id_other);
    }
}

TEST(Compare, EtaOfAUniformShiftIsSqrtNTimesTheShift) {
    const BeadList a = random_beads(200, 2);
    BeadList b = a;
    for (auto& x : b) {
        x.centre_um[0] += 3.0;
        x.centre_um[1] -= 4.0;  // |shift| = 5 um
    }
    const CompareResult r = compare_beads(a, b);
    EXPECT_EQ(r.matched, 200u);
    EXPECT_NEAR(r.eta_um, std::sqrt(200.0) * 5.0, 1e-9);
    EXPECT_NEAR(r.mean_displacement_um, 5.0, 1e-9);
    EXPECT_NEAR(r.median_displacement_um, 5.0, 1e-9);
    EXPECT_NEAR(r.max_displacement_um, 5.0, 1e-9);
    EXPECT_TRUE(r.moved.empty());  // below the median radius
}

TEST(Compare, PositionPairingFindsBeadsWhoseIdsAndOrderChanged) {
    const BeadList a = random_beads(400, 3);
    BeadList b = a;
    std::mt19937_64 rng(7);
    std::normal_distribution<double> n(0, 20);
    for (auto& x : b) {
        for (auto& c : x.centre_um) c += n(rng);
        x.id += 10000;  // separately segmented: new ids
    }
    std::shuffle(b.begin(), b.end(), rng);
    const CompareResult r = compare_beads(a, b);
    EXPECT_EQ(r.matched, 400u);
    for (const auto& p : r.pairs) EXPECT_EQ(p.id_other, p.id_ref + 10000);
    // Id pairing finds none of them.
    CompareOptions o;
    o.mode = PairMode::Id;
    const CompareResult byid = compare_beads(a, b, o);
    EXPECT_EQ(byid.matched, 0u);
    EXPECT_EQ(byid.unmatched_reference, 400u);
    EXPECT_EQ(byid.unmatched_other, 400u);
}

// Greedy nearest-first pairing takes B-P (0.9) and leaves A and Q unpaired;
// the optimal assignment pairs A-P (1.1) and B-Q (1.0).
TEST(Compare, AssignmentIsGloballyOptimalNotGreedy) {
    const BeadList ref = {bead(1, 0, 0, 0, 100), bead(2, 200, 0, 0, 100)};
    const BeadList other = {bead(11, 110, 0, 0, 100), bead(12, 300, 0, 0, 100)};
    CompareOptions o;
    o.max_distance_um = 150;
    const CompareResult r = compare_beads(ref, other, o);
    ASSERT_EQ(r.matched, 2u);
    EXPECT_EQ(r.pairs[0].id_other, 11);
    EXPECT_EQ(r.pairs[1].id_other, 12);
    EXPECT_NEAR(r.eta_um, std::sqrt(110.0 * 110 + 100.0 * 100), 1e-9);
}

// The sparse solver against brute force over every partial assignment.
TEST(Compare, SparseAssignmentEqualsBruteForceOnRandomSmallProblems) {
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(0, 1);
    for (int trial = 0; trial < 200; ++trial) {
        const std::size_t rows = 1 + trial % 6, cols = 1 + (trial / 6) % 6;
        std::vector<std::size_t> er, ec;
        std::vector<double> cost;
        std::vector<std::vector<double>> c(rows, std::vector<double>(cols, -1));
        for (std::size_t i = 0; i < rows; ++i)
            for (std::size_t j = 0; j < cols; ++j)
                if (u(rng) < 0.6) {
                    c[i][j] = std::round(u(rng) * 100) / 10;  // ties happen
                    er.push_back(i);
                    ec.push_back(j);
                    cost.push_back(c[i][j]);
                }
        const double unassigned = 6.0;
        const auto sol = solve_sparse_assignment(rows, cols, er, ec, cost, unassigned);
        double got = 0;
        std::vector<int> used(cols, 0);
        for (std::size_t i = 0; i < rows; ++i) {
            if (sol[i] < 0) {
                got += unassigned;
                continue;
            }
            ASSERT_GE(c[i][std::size_t(sol[i])], 0) << "not an edge";
            ASSERT_EQ(used[std::size_t(sol[i])]++, 0) << "column used twice";
            got += c[i][std::size_t(sol[i])];
        }
        double best = 1e300;
        std::vector<int> taken(cols, 0);
        std::function<void(std::size_t, double)> rec = [&](std::size_t i, double acc) {
            if (i == rows) {
                best = std::min(best, acc);
                return;
            }
            rec(i + 1, acc + unassigned);
            for (std::size_t j = 0; j < cols; ++j) {
                if (c[i][j] < 0 || taken[j]) continue;
                taken[j] = 1;
                rec(i + 1, acc + c[i][j]);
                taken[j] = 0;
            }
        };
        rec(0, 0.0);
        EXPECT_NEAR(got, best, 1e-9) << "trial " << trial;
    }
}

TEST(Compare, DischargedBeadsAreCountedAndListedNotDropped) {
    const BeadList a = random_beads(100, 4);
    BeadList b(a.begin(), a.end() - 7);  // 7 beads left through the hole
    b.push_back(bead(5000, -9000, -9000, -9000, 275));  // one bead only in the other list
    for (const PairMode m : {PairMode::Position, PairMode::Id}) {
        CompareOptions o;
        o.mode = m;
        const CompareResult r = compare_beads(a, b, o);
        EXPECT_EQ(r.matched, 93u);
        EXPECT_EQ(r.unmatched_reference, 7u);
        EXPECT_EQ(r.unmatched_other, 1u);
        EXPECT_EQ(r.unmatched_other_ids, std::vector<std::int64_t>{5000});
        for (std::size_t k = 0; k < 7; ++k) EXPECT_EQ(r.unmatched_reference_ids[k], a[93 + k].id);
    }
}

TEST(Compare, BeadsWhoseRadiiDisagreeAreNotPairedByPosition) {
    const BeadList ref = {bead(1, 0, 0, 0, 275)};
    const BeadList other = {bead(2, 5, 0, 0, 150)};
    const CompareResult r = compare_beads(ref, other);
    EXPECT_EQ(r.matched, 0u);
    CompareOptions o;
    o.radius_tolerance = 0.5;
    EXPECT_EQ(compare_beads(ref, other, o).matched, 1u);
}

TEST(Compare, HistogramMovedAndOutliersAccountForEveryPair) {
    BeadList a = random_beads(200, 6);
    BeadList b = a;
    std::mt19937_64 rng(9);
    std::normal_distribution<double> n(0, 5);
    for (auto& x : b)
        for (auto& c : x.centre_um) c += n(rng);
    for (int k = 0; k < 3; ++k) b[std::size_t(k * 50)].centre_um[2] -= 400;  // three fell far
    CompareOptions o;
    o.mode = PairMode::Id;
    const CompareResult r = compare_beads(a, b, o);
    std::size_t total = 0;
    for (auto c : r.histogram) total += c;
    EXPECT_EQ(total, r.matched);
    EXPECT_EQ(r.histogram.back(), std::size_t(std::count_if(r.pairs.begin(), r.pairs.end(), [&](const BeadPair& p) {
                  return p.displacement_um >= r.histogram_bin_um * double(r.histogram.size() - 1);
              })));
    ASSERT_EQ(r.outliers.size(), 3u);
    ASSERT_EQ(r.moved.size(), 3u);
    for (std::size_t k = 0; k < 3; ++k) EXPECT_EQ(r.pairs[r.outliers[k]].id_ref, a[k * 50].id);
    const auto j = nlohmann::json::parse(format_compare_json(r));
    for (const char* key : {"matched", "eta_um", "mean_displacement_um", "median_displacement_um",
                            "max_displacement_um", "unmatched_reference", "unmatched_other"}) {
        EXPECT_TRUE(j.contains(key)) << key;
    }
    EXPECT_EQ(j["outliers"], 3);
    EXPECT_EQ(j["matched"], 200);
    const std::string csv = format_pairs_csv(r);
    EXPECT_EQ(csv.rfind("id_ref,id_other,displacement_um\n", 0), 0u);
    EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 201);
}

TEST(Compare, BadInputIsRefused) {
    BeadList a = {bead(1, 0, 0, 0, 100), bead(1, 500, 0, 0, 100)};
    CompareOptions o;
    o.mode = PairMode::Id;
    EXPECT_THROW(compare_beads(a, a, o), InvalidInput);  // duplicate id
    a[1].id = 2;
    a[1].centre_um[0] = std::nan("");
    EXPECT_THROW(compare_beads(a, a), InvalidInput);
    EXPECT_THROW(parse_pair_mode("nearest"), InvalidInput);
    EXPECT_EQ(compare_beads({}, {}).matched, 0u);
}

TEST(Compare, TwoThousandBeadListsReportTheirTime) {
    const BeadList a = random_beads(2000, 8, 9000);
    BeadList b = a;
    std::mt19937_64 rng(10);
    std::normal_distribution<double> n(0, 30);
    for (auto& x : b) {
        for (auto& c : x.centre_um) c += n(rng);
        x.id += 1;  // ids differ: position pairing
    }
    std::shuffle(b.begin(), b.end(), rng);
    const auto t0 = std::chrono::steady_clock::now();
    const CompareResult r = compare_beads(a, b);
    const auto t1 = std::chrono::steady_clock::now();
    std::printf("[ timing   ] compare of two 2000-bead lists by position: %.1f ms\n",
                std::chrono::duration<double, std::milli>(t1 - t0).count());
    EXPECT_EQ(r.matched, 2000u);
    std::size_t correct = 0;
    for (const auto& p : r.pairs) correct += p.id_other == p.id_ref + 1;
    EXPECT_EQ(correct, 2000u);
}

}  // namespace
}  // namespace tomodem
