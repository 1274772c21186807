// Comparing two bead lists (Tsukahara et al., Phys. Rev. E 77, 061306 (2008),
// Sec. IV B): pairing, eta_t of eq. (7), displacement statistics and the
// histogram of Fig. 13, beads that moved, outliers listed rather than dropped.
//
// Pairing by id (two states of the same beads) or by position: a globally
// optimal assignment minimising sum |x_ref - x_other|^2 over candidate pairs
// closer than max_distance whose radii agree, each reference bead allowed to
// stay unpaired at cost max_distance^2. Candidates come from a cell grid of
// cell size max_distance; the assignment is solved exactly by successive
// shortest augmenting paths (Dijkstra on reduced costs, the sparse
// Jonker-Volgenant / Hungarian scheme), so 2000 beads take milliseconds.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "tomodem/beads.hpp"
#include "tomodem/progress.hpp"

namespace tomodem {

enum class PairMode { Position, Id };
PairMode parse_pair_mode(const std::string& s);  // "position" | "id"; InvalidInput otherwise
std::string to_string(PairMode m);

struct CompareOptions {
    PairMode mode = PairMode::Position;
    // Position mode: largest centre distance of a pair; <= 0: twice the median
    // radius of the reference.
    double max_distance_um = 0.0;
    // Position mode: radii agree when |r_ref - r_other| <= this * max(r_ref, r_other).
    double radius_tolerance = 0.25;
    // Beads that moved more than this are listed; <= 0: the median reference radius.
    double moved_threshold_um = 0.0;
    int histogram_bins = 40;
};

struct BeadPair {
    std::size_t ref = 0, other = 0;  // indices into the two lists
    std::int64_t id_ref = 0, id_other = 0;
    double displacement_um = 0.0;    // |x_other - x_ref|
    double radius_change_um = 0.0;   // r_other - r_ref
};

struct CompareResult {
    PairMode mode = PairMode::Position;
    std::vector<BeadPair> pairs;  // in reference order
    std::size_t matched = 0, unmatched_reference = 0, unmatched_other = 0;
    std::vector<std::int64_t> unmatched_reference_ids, unmatched_other_ids;
    double eta_um = 0.0;  // eq. (7): sqrt(sum over pairs |x_ref - x_other|^2)
    double mean_displacement_um = 0.0, median_displacement_um = 0.0, max_displacement_um = 0.0;
    double rms_displacement_um = 0.0;
    double max_distance_um = 0.0;  // used for position pairing
    // Fig. 13: counts of displacements in [k w, (k+1) w), k = 0..bins-1, the last
    // bin closed; w = max displacement / bins.
    double histogram_bin_um = 0.0;
    std::vector<std::size_t> histogram;
    double moved_threshold_um = 0.0;
    std::vector<std::size_t> moved;     // indices into pairs, displacement > threshold
    double outlier_threshold_um = 0.0;  // Tukey's far-out fence Q3 + 3 IQR
    std::vector<std::size_t> outliers;  // indices into pairs
};

CompareResult compare_beads(const BeadList& reference, const BeadList& other, const CompareOptions& opt = {},
                            const Progress& progress = {});

// Minimum-cost assignment on a sparse bipartite graph with an optional
// "unassigned" cost per row: edges (row, col, cost), cost >= 0. Returns col per
// row, -1 for rows left unassigned (at cost unassigned_cost each). Exact.
std::vector<std::ptrdiff_t> solve_sparse_assignment(std::size_t rows, std::size_t cols,
                                                    const std::vector<std::size_t>& edge_row,
                                                    const std::vector<std::size_t>& edge_col,
                                                    const std::vector<double>& edge_cost, double unassigned_cost);

// The compare output of CONTRACT.md ("compare output (JSON)") plus the lists,
// histogram and thresholds; and the --pairs CSV: id_ref,id_other,displacement_um.
std::string format_compare_json(const CompareResult& r);
std::string format_pairs_csv(const CompareResult& r);

}  // namespace tomodem
