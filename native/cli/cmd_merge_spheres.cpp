// tomodem merge-spheres: the automatic merge of over-segmented regions alone,
// on a label image (fit-spheres without its split; tomodem/bead_edit.hpp).
#include <iostream>

#include "command.hpp"
#include "label_inputs.hpp"
#include "progress_bar.hpp"
#include "tomodem/bead_edit.hpp"
#include "tomodem/distance.hpp"
#include "tomodem/io.hpp"
#include "tomodem/segment.hpp"

namespace tomodem::cli {
namespace {

int run_merge_spheres(Args& a) {
    const std::string in = a.positional(0, "LABELS.tif");
    const std::string out = a.required("out");
    const auto beads_path = a.option("beads");
    const auto dist_path = a.option("distance");
    const auto voxel = a.triple("voxel-um");
    const auto overlap = a.number("merge-overlap");
    const auto aspect = a.number("max-aspect");
    a.finish(1);
    LabelVolume L = read_label_input(in, voxel);
    const Volume<float> d = distance_for_labels(L, in, dist_path);
    SphereFitOptions o;
    if (overlap) o.merge_overlap = *overlap;
    if (aspect) {
        if (!(*aspect >= 1)) throw InvalidInput("--max-aspect must be at least 1");
        o.merge_max_aspect = *aspect;
    }
    std::optional<BeadList> beads;
    if (beads_path) beads = read_beads_csv(*beads_path);
    const MergeResult r = merge_over_segmentation(L, d, beads ? &*beads : nullptr, o,
                                                  Progress(terminal_progress(), "merge spheres"));
    write_beads_csv(out, r.beads);
    std::cerr << "merge-spheres: " << r.beads.size() << " beads (" << r.report.groups << " merged groups, "
              << r.report.removed << " removed)\n";
    return 0;
}

const CommandRegistration reg({
    "merge-spheres",
    "merge over-segmented regions of a label image: LABELS.tif -> BEADS.csv",
    R"(usage: tomodem merge-spheres LABELS.tif --out OUT.csv [--beads BEADS.csv] [--distance DISTANCE.tif]
                             [--voxel-um S] [--merge-overlap F] [--max-aspect A]

Merges adjacent regions whose volume-equivalent spheres overlap by more than
F (default 0.6) of the smaller radius and whose union is round (aspect below
A, default 1.3) and of one bead's volume: the merge of fit-spheres, without
its split. Without --beads, OUT.csv is the fit of every region (status
merged where regions were merged, flags as fit-spheres sets them). With
--beads (ids = labels, as fit-spheres and segment write them), OUT.csv is
that list with each merged group replaced by one bead (the smallest id of
the group, status merged); every other bead is kept as it was.
--distance gives the distance map (default: computed from the labels).)",
    run_merge_spheres,
});

}  // namespace
}  // namespace tomodem::cli
