// Pairing and comparison of two bead lists (tomodem/compare.hpp).
#include "tomodem/compare.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <queue>
#include <sstream>
#include <unordered_map>

#include "tomodem/error.hpp"

namespace tomodem {

PairMode parse_pair_mode(const std::string& s) {
    if (s == "position") return PairMode::Position;
    if (s == "id") return PairMode::Id;
    throw InvalidInput("--pair: '" + s + "' is not one of position, id");
}

std::string to_string(PairMode m) { return m == PairMode::Id ? "id" : "position"; }

std::vector<std::ptrdiff_t> solve_sparse_assignment(std::size_t rows, std::size_t cols,
                                                    const std::vector<std::size_t>& edge_row,
                                                    const std::vector<std::size_t>& edge_col,
                                                    const std::vector<double>& edge_cost, double unassigned_cost) {
    if (edge_row.size() != edge_col.size() || edge_row.size() != edge_cost.size()) {
        throw InvalidInput("assignment: edge arrays differ in length");
    }
    if (!(unassigned_cost >= 0) || !std::isfinite(unassigned_cost)) {
        throw InvalidInput("assignment: the unassigned cost must be finite and >= 0");
    }
    // Rows' adjacency (CSR), sorted by column so the result never depends on
    // the order the edges came in; column cols + r is row r's private
    // "unassigned" column.
    const std::size_t ncols = cols + rows;
    std::vector<std::size_t> start(rows + 1, 0);
    for (std::size_t e = 0; e < edge_row.size(); ++e) {
        if (edge_row[e] >= rows || edge_col[e] >= cols) throw InvalidInput("assignment: edge index out of range");
        if (!(edge_cost[e] >= 0) || !std::isfinite(edge_cost[e])) {
            throw InvalidInput("assignment: edge costs must be finite and >= 0");
        }
        ++start[edge_row[e] + 1];
    }
    for (std::size_t r = 0; r < rows; ++r) start[r + 1] += start[r] + 1;  // +1: the dummy
    std::vector<std::pair<std::size_t, double>> adj(start[rows]);
    std::vector<std::size_t> fill(start.begin(), start.end() - 1);
    for (std::size_t e = 0; e < edge_row.size(); ++e) adj[fill[edge_row[e]]++] = {edge_col[e], edge_cost[e]};
    for (std::size_t r = 0; r < rows; ++r) {
        adj[fill[r]++] = {cols + r, unassigned_cost};
        std::sort(adj.begin() + std::ptrdiff_t(start[r]), adj.begin() + std::ptrdiff_t(start[r + 1]));
    }

    // Dual potentials: reduced cost w - u[r] - v[c] >= 0 on every edge, 0 on matched ones.
    std::vector<double> u(rows, 0.0), v(ncols, 0.0);
    for (std::size_t r = 0; r < rows; ++r) {
        double m = std::numeric_limits<double>::infinity();
        for (std::size_t k = start[r]; k < start[r + 1]; ++k) m = std::min(m, adj[k].second);
        u[r] = m;
    }
    constexpr std::size_t kNone = std::numeric_limits<std::size_t>::max();
    std::vector<std::size_t> match_col(ncols, kNone), match_row(rows, kNone), pred(ncols, kNone);
    std::vector<double> dist(ncols, std::numeric_limits<double>::infinity());
    std::vector<char> done(ncols, 0);
    std::vector<std::size_t> touched, finals;
    using Item = std::pair<double, std::size_t>;

    for (std::size_t s = 0; s < rows; ++s) {
        std::priority_queue<Item, std::vector<Item>, std::greater<Item>> heap;
        touched.clear();
        finals.clear();
        auto relax = [&](std::size_t r, double base) {
            for (std::size_t k = start[r]; k < start[r + 1]; ++k) {
                const std::size_t c = adj[k].first;
                if (done[c]) continue;
                const double nd = base + std::max(0.0, adj[k].second - u[r] - v[c]);
                if (nd < dist[c]) {
                    if (std::isinf(dist[c])) touched.push_back(c);
                    dist[c] = nd;
                    pred[c] = r;
                    heap.push({nd, c});
                }
            }
        };
        relax(s, 0.0);
        std::size_t sink = kNone;
        double dsink = 0.0;
        while (!heap.empty()) {
            const auto [d, c] = heap.top();
            heap.pop();
            if (done[c] || d > dist[c]) continue;
            done[c] = 1;
            finals.push_back(c);
            if (match_col[c] == kNone) {
                sink = c;
                dsink = d;
                break;
            }
            relax(match_col[c], d);
        }
        if (sink == kNone) throw Error("assignment: no augmenting path (internal error)");
        // Johnson's potential update over the finalised nodes (distances capped at dsink).
        u[s] += dsink;
        for (std::size_t c : finals) {
            if (c == sink) continue;
            v[c] += dist[c] - dsink;
            u[match_col[c]] += dsink - dist[c];
        }
        // Augment along the shortest path.
        for (std::size_t c = sink;;) {
            const std::size_t r = pred[c];
            const std::size_t prev = match_row[r];
            match_row[r] = c;
            match_col[c] = r;
            if (r == s) break;
            c = prev;
        }
        for (std::size_t c : touched) {
            dist[c] = std::numeric_limits<double>::infinity();
            done[c] = 0;
        }
    }
    std::vector<std::ptrdiff_t> out(rows, -1);
    for (std::size_t r = 0; r < rows; ++r) {
        if (match_row[r] < cols) out[r] = std::ptrdiff_t(match_row[r]);
    }
    return out;
}

namespace {

void check_list(const BeadList& b, const char* what) {
    for (const auto& x : b) {
        for (double c : x.centre_um) {
            if (!std::isfinite(c)) throw InvalidInput(std::string(what) + ": bead " + std::to_string(x.id) + " has a non-finite centre");
        }
        if (!(x.radius_um > 0) || !std::isfinite(x.radius_um)) {
            throw InvalidInput(std::string(what) + ": bead " + std::to_string(x.id) + " has a non-positive radius");
        }
    }
}

double dist2(const Bead& a, const Bead& b) {
    const double dx = a.centre_um[0] - b.centre_um[0], dy = a.centre_um[1] - b.centre_um[1],
                 dz = a.centre_um[2] - b.centre_um[2];
    return dx * dx + dy * dy + dz * dz;
}

double quantile_sorted(const std::vector<double>& s, double q) {
    if (s.empty()) return 0.0;
    const double pos = q * double(s.size() - 1);
    const std::size_t i = std::size_t(pos);
    const double f = pos - double(i);
    return i + 1 < s.size() ? s[i] * (1 - f) + s[i + 1] * f : s[i];
}

double median_radius(const BeadList& b) {
    std::vector<double> r;
    for (const auto& x : b) r.push_back(x.radius_um);
    std::sort(r.begin(), r.end());
    return quantile_sorted(r, 0.5);
}

}  // namespace

CompareResult compare_beads(const BeadList& ref, const BeadList& other, const CompareOptions& opt,
                            const Progress& progress) {
    check_list(ref, "reference");
    check_list(other, "other");
    if (opt.histogram_bins < 1 || opt.histogram_bins > 100000) throw InvalidInput("histogram bins must be 1..100000");
    if (!(opt.radius_tolerance >= 0)) throw InvalidInput("radius tolerance must be >= 0");
    CompareResult res;
    res.mode = opt.mode;
    std::vector<std::ptrdiff_t> match(ref.size(), -1);
    progress.report(0.0);
    if (opt.mode == PairMode::Id) {
        std::unordered_map<std::int64_t, std::size_t> by_id;
        for (std::size_t j = 0; j < other.size(); ++j) {
            if (!by_id.emplace(other[j].id, j).second) {
                throw InvalidInput("other: duplicate id " + std::to_string(other[j].id));
            }
        }
        std::unordered_map<std::int64_t, char> seen;
        for (std::size_t i = 0; i < ref.size(); ++i) {
            if (!seen.emplace(ref[i].id, 1).second) throw InvalidInput("reference: duplicate id " + std::to_string(ref[i].id));
            const auto it = by_id.find(ref[i].id);
            if (it != by_id.end()) match[i] = std::ptrdiff_t(it->second);
        }
    } else {
        const double dmax = opt.max_distance_um > 0 ? opt.max_distance_um : 2.0 * median_radius(ref);
        res.max_distance_um = dmax;
        if (!ref.empty() && !other.empty()) {
            if (!(dmax > 0) || !std::isfinite(dmax)) throw InvalidInput("max pair distance must be positive");
            // Cell grid of cell size dmax over the other list.
            auto key = [&](const Bead& b, int dx, int dy, int dz) {
                const auto c = [&](double x, int d) { return std::int64_t(std::floor(x / dmax)) + d; };
                return (c(b.centre_um[0], dx) * 73856093) ^ (c(b.centre_um[1], dy) * 19349663) ^
                       (c(b.centre_um[2], dz) * 83492791);
            };
            std::unordered_map<std::int64_t, std::vector<std::size_t>> grid;
            for (std::size_t j = 0; j < other.size(); ++j) grid[key(other[j], 0, 0, 0)].push_back(j);
            std::vector<std::size_t> er, ec;
            std::vector<double> cost;
            std::vector<std::size_t> cand;
            for (std::size_t i = 0; i < ref.size(); ++i) {
                cand.clear();
                for (int dx = -1; dx <= 1; ++dx)
                    for (int dy = -1; dy <= 1; ++dy)
                        for (int dz = -1; dz <= 1; ++dz) {
                            const auto it = grid.find(key(ref[i], dx, dy, dz));
                            if (it == grid.end()) continue;
                            for (std::size_t j : it->second) cand.push_back(j);
                        }
                std::sort(cand.begin(), cand.end());
                cand.erase(std::unique(cand.begin(), cand.end()), cand.end());  // hash collisions
                for (std::size_t j : cand) {
                    const double d2 = dist2(ref[i], other[j]);
                    if (d2 > dmax * dmax) continue;
                    const double rr = std::max(ref[i].radius_um, other[j].radius_um);
                    if (std::fabs(ref[i].radius_um - other[j].radius_um) > opt.radius_tolerance * rr) continue;
                    er.push_back(i);
                    ec.push_back(j);
                    cost.push_back(d2);
                }
            }
            progress.report(0.3);
            match = solve_sparse_assignment(ref.size(), other.size(), er, ec, cost, dmax * dmax);
        }
    }
    progress.report(0.8);
    std::vector<char> other_used(other.size(), 0);
    double ss = 0;
    std::vector<double> disp;
    for (std::size_t i = 0; i < ref.size(); ++i) {
        if (match[i] < 0) {
            res.unmatched_reference_ids.push_back(ref[i].id);
            continue;
        }
        const std::size_t j = std::size_t(match[i]);
        other_used[j] = 1;
        BeadPair p;
        p.ref = i;
        p.other = j;
        p.id_ref = ref[i].id;
        p.id_other = other[j].id;
        const double d2 = dist2(ref[i], other[j]);
        p.displacement_um = std::sqrt(d2);
        p.radius_change_um = other[j].radius_um - ref[i].radius_um;
        ss += d2;
        disp.push_back(p.displacement_um);
        res.pairs.push_back(p);
    }
    for (std::size_t j = 0; j < other.size(); ++j)
        if (!other_used[j]) res.unmatched_other_ids.push_back(other[j].id);
    res.matched = res.pairs.size();
    res.unmatched_reference = res.unmatched_reference_ids.size();
    res.unmatched_other = res.unmatched_other_ids.size();
    res.eta_um = std::sqrt(ss);
    res.moved_threshold_um = opt.moved_threshold_um > 0 ? opt.moved_threshold_um : median_radius(ref);
    res.histogram.assign(std::size_t(opt.histogram_bins), 0);
    if (!disp.empty()) {
        std::vector<double> sorted = disp;
        std::sort(sorted.begin(), sorted.end());
        double sum = 0;
        for (double d : disp) sum += d;  // reference order: the same sum whatever the sort does
        res.mean_displacement_um = sum / double(disp.size());
        res.median_displacement_um = quantile_sorted(sorted, 0.5);
        res.max_displacement_um = sorted.back();
        res.rms_displacement_um = std::sqrt(ss / double(disp.size()));
        const double q1 = quantile_sorted(sorted, 0.25), q3 = quantile_sorted(sorted, 0.75);
        res.outlier_threshold_um = q3 + 3.0 * (q3 - q1);
        res.histogram_bin_um = res.max_displacement_um / opt.histogram_bins;
        for (std::size_t k = 0; k < res.pairs.size(); ++k) {
            const double d = res.pairs[k].displacement_um;
            std::size_t bin = res.histogram_bin_um > 0 ? std::size_t(d / res.histogram_bin_um) : 0;
            bin = std::min(bin, res.histogram.size() - 1);
            ++res.histogram[bin];
            if (d > res.moved_threshold_um) res.moved.push_back(k);
            if (d > res.outlier_threshold_um) res.outliers.push_back(k);
        }
    }
    progress.report(1.0);
    return res;
}

std::string format_compare_json(const CompareResult& r) {
    nlohmann::json j;
    j["pair_mode"] = to_string(r.mode);
    j["matched"] = r.matched;
    j["eta_um"] = r.eta_um;
    j["mean_displacement_um"] = r.mean_displacement_um;
    j["median_displacement_um"] = r.median_displacement_um;
    j["max_displacement_um"] = r.max_displacement_um;
    j["rms_displacement_um"] = r.rms_displacement_um;
    j["unmatched_reference"] = r.unmatched_reference;
    j["unmatched_other"] = r.unmatched_other;
    j["unmatched_reference_ids"] = r.unmatched_reference_ids;
    j["unmatched_other_ids"] = r.unmatched_other_ids;
    if (r.mode == PairMode::Position) j["max_pair_distance_um"] = r.max_distance_um;
    j["histogram"] = {{"bin_width_um", r.histogram_bin_um}, {"counts", r.histogram}};
    j["moved_threshold_um"] = r.moved_threshold_um;
    j["moved"] = r.moved.size();
    std::vector<std::int64_t> moved_ids;
    for (std::size_t k : r.moved) moved_ids.push_back(r.pairs[k].id_ref);
    j["moved_ids"] = moved_ids;
    j["outlier_threshold_um"] = r.outlier_threshold_um;
    j["outliers"] = r.outliers.size();
    nlohmann::json list = nlohmann::json::array();
    for (std::size_t k : r.outliers) {
        list.push_back({{"id_ref", r.pairs[k].id_ref},
                        {"id_other", r.pairs[k].id_other},
                        {"displacement_um", r.pairs[k].displacement_um}});
    }
    j["outlier_pairs"] = list;
    return j.dump(2) + "\n";
}

std::string format_pairs_csv(const CompareResult& r) {
    std::ostringstream o;
    o.precision(10);
    o << "id_ref,id_other,displacement_um\n";
    for (const auto& p : r.pairs) o << p.id_ref << ',' << p.id_other << ',' << p.displacement_um << '\n';
    return o.str();
}

}  // namespace tomodem
