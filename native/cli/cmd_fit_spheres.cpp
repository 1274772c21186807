// tomodem fit-spheres: labels -> beads (fit, merge, split, flag; optional refinement).
#include <iostream>

#include "command.hpp"
#include "label_inputs.hpp"
#include "progress_bar.hpp"
#include "tomodem/distance.hpp"
#include "tomodem/io.hpp"
#include "tomodem/segment.hpp"

namespace tomodem::cli {
namespace {

int run_fit_spheres(Args& a) {
    const std::string in = a.positional(0, "LABELS.tif");
    const std::string out = a.required("out");
    const auto voxel = a.triple("voxel-um");
    const auto dist_path = a.option("distance");
    const auto gray = a.option("gray");
    const auto h = a.number("h-um");
    const auto container = a.option("container");
    a.finish(1);
    LabelVolume L = read_label_input(in, voxel);
    const Volume<float> d = distance_for_labels(L, in, dist_path);
    SphereFitOptions o;
    if (h) o.h_um = *h;
    else {
        double mx = 0;
        for (float v : d.values()) mx = std::max<double>(mx, v);
        o.h_um = 0.3 * mx;
    }
    SphereFitResult r = fit_spheres(L, d, o, Progress(terminal_progress(), "fit spheres"));
    if (gray) {
        TiffSlabReader reader(*gray);
        const Dims gd = reader.info().dims;
        // The gray image may be at a finer scale than the labels: same field of view.
        const Spacing gs{L.spacing().x * double(L.nx()) / double(gd.nx), L.spacing().y * double(L.ny()) / double(gd.ny),
                         L.spacing().z * double(L.nz()) / double(gd.nz)};
        RefineOptions ro;
        ro.detection_voxel_um = std::min({L.spacing().x, L.spacing().y, L.spacing().z});
        if (container) ro.container = read_container_json(*container);
        refine_beads_from_tiff(*gray, gs, r.beads, ro, Progress(terminal_progress(), "refine"));
    }
    write_beads_csv(out, r.beads);
    std::cerr << "fit-spheres: " << r.beads.size() << " beads (" << r.report.merged << " merged, " << r.report.split
              << " split, " << r.report.flagged << " flagged)\n";
    return 0;
}

const CommandRegistration reg({
    "fit-spheres",
    "label image -> beads (fit, merge, split, flag; --gray refines)",
    R"(usage: tomodem fit-spheres LABELS.tif --out BEADS.csv [--distance DISTANCE.tif] [--gray TOMOGRAM]
                           [--h-um H] [--container CONTAINER.json] [--voxel-um S]

Volume-equivalent sphere of every region; merges over-segmentation, splits or
flags under-segmentation and bad cuts, flags beads cut by the border.
--gray refines every bead against the full-resolution gray tomograph (same
field of view), read by slabs; --container excludes the wall from that fit.)",
    run_fit_spheres,
});

}  // namespace
}  // namespace tomodem::cli
