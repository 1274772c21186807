// tomodem compare REFERENCE.csv OTHER.csv: pairs two bead lists and reports
// eta_t of eq. (7) and the displacement statistics (CONTRACT.md "compare output").
#include <algorithm>
#include <cstdio>
#include <iostream>

#include "command.hpp"
#include "progress_bar.hpp"
#include "tomodem/compare.hpp"
#include "tomodem/error.hpp"
#include "tomodem/io.hpp"
#include "tomodem/plot.hpp"

namespace tomodem::cli {
namespace {

int run(Args& a) {
    const std::string ref_path = a.positional(0, "REFERENCE.csv");
    const std::string other_path = a.positional(1, "OTHER.csv");
    CompareOptions o;
    if (auto m = a.option("pair")) o.mode = parse_pair_mode(*m);
    if (auto d = a.number("max-distance-um")) {
        if (!(*d > 0)) throw InvalidInput("--max-distance-um: must be > 0, got " + std::to_string(*d));
        o.max_distance_um = *d;
    }
    if (auto t = a.number("radius-tol")) {
        if (!(*t >= 0)) throw InvalidInput("--radius-tol: must be >= 0, got " + std::to_string(*t));
        o.radius_tolerance = *t;
    }
    if (auto m = a.number("moved-um")) {
        if (!(*m > 0)) throw InvalidInput("--moved-um: must be > 0, got " + std::to_string(*m));
        o.moved_threshold_um = *m;
    }
    if (auto b = a.integer("bins")) {
        if (*b < 1 || *b > 100000) throw InvalidInput("--bins: must be 1..100000, got " + std::to_string(*b));
        o.histogram_bins = int(*b);
    }
    const auto json_path = a.option("json");
    const auto pairs_path = a.option("pairs");
    const auto plot_path = a.option("plot");
    a.finish(2);

    const BeadList ref = read_beads_csv(ref_path);
    const BeadList other = read_beads_csv(other_path);
    const CompareResult r = compare_beads(ref, other, o, Progress(terminal_progress(), "compare"));
    const std::string json = format_compare_json(r);
    if (pairs_path) write_file_atomic(*pairs_path, format_pairs_csv(r));
    if (plot_path) {
        // Fig. 13: the histogram of displacements.
        Plot p("Displacements (" + std::to_string(r.matched) + " pairs, " + std::to_string(r.outliers.size()) +
                   " outliers)",
               "displacement (um)", "beads");
        std::vector<double> x, y;
        for (std::size_t k = 0; k < r.histogram.size(); ++k) {
            x.push_back((double(k) + 0.5) * r.histogram_bin_um);
            y.push_back(double(r.histogram[k]));
        }
        p.bars(x, y, 0.9 * std::max(r.histogram_bin_um, 1e-9));
        p.write_png(*plot_path);
    }
    if (json_path) {
        write_file_atomic(*json_path, json);
        std::printf("matched %zu, eta %.3f um, mean %.3f um, median %.3f um, max %.3f um, unmatched %zu / %zu, "
                    "%zu moved > %.1f um, %zu outliers\n",
                    r.matched, r.eta_um, r.mean_displacement_um, r.median_displacement_um, r.max_displacement_um,
                    r.unmatched_reference, r.unmatched_other, r.moved.size(), r.moved_threshold_um, r.outliers.size());
    } else {
        std::cout << json;
    }
    return 0;
}

const CommandRegistration reg{Command{
    "compare", "pair two bead lists, eta_t (eq. 7) and displacement statistics",
    "usage: tomodem compare REFERENCE.csv OTHER.csv [--pair position|id] [--json OUT.json] [--pairs PAIRS.csv]\n"
    "\n"
    "Pairs the beads of two lists and reports eta_um = sqrt(sum |x_ref - x_other|^2) (eq. 7\n"
    "of Tsukahara et al. 2008), displacement statistics, the histogram (Fig. 13), beads that\n"
    "moved, outliers, and the unpaired beads of each list (counted and listed).\n"
    "\n"
    "options:\n"
    "  --pair position|id     position (default): globally optimal assignment on centre\n"
    "                         distance with radius agreement; id: same id in both lists\n"
    "  --json OUT.json        write the summary there (default: print it on stdout)\n"
    "  --pairs PAIRS.csv      one row per pair: id_ref,id_other,displacement_um\n"
    "  --plot HIST.png        the displacement histogram (Fig. 13) as a PNG\n"
    "  --max-distance-um D    largest distance of a position pair (default 2 x median radius)\n"
    "  --radius-tol T         radii agree when |r1 - r2| <= T max(r1, r2) (default 0.25)\n"
    "  --moved-um M           list beads that moved more than M (default: median radius)\n"
    "  --bins N               histogram bins (default 40)\n",
    run}};

}  // namespace
}  // namespace tomodem::cli
