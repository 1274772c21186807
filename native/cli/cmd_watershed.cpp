// tomodem watershed: distance map -> labels (one region per bead).
#include <iostream>

#include "command.hpp"
#include "progress_bar.hpp"
#include "tomodem/preprocess.hpp"
#include "tomodem/segment.hpp"
#include "tomodem/watershed.hpp"

namespace tomodem::cli {
namespace {

int run_watershed(Args& a) {
    const std::string in = a.positional(0, "DISTANCE.tif");
    const std::string out = a.required("out");
    const auto voxel = a.triple("voxel-um");
    const auto h = a.number("h-um");
    const auto r = a.number("bead-radius-um");
    a.finish(1);
    Volume<float> d = read_tiff_as<float>(in);
    if (voxel) d.set_spacing(Spacing{(*voxel)[0], (*voxel)[1], (*voxel)[2]});
    WatershedOptions o;
    if (h) {
        o.h_um = *h;
    } else {
        double radius = r ? *r : 0.0;
        if (!r) {
            // Mean distance inside a ball is a quarter of its radius.
            double sum = 0;
            std::size_t n = 0;
            for (float v : d.values())
                if (v > 0) sum += v, ++n;
            radius = n ? 4.0 * sum / double(n) : 0.0;
        }
        o.h_um = std::max(std::min({d.spacing().x, d.spacing().y, d.spacing().z}), 0.3 * radius);
    }
    const WatershedResult w = watershed(d, o, Progress(terminal_progress(), "watershed"));
    write_labels_tiff(out, w.labels);
    std::cerr << "watershed: " << w.count << " regions (h " << o.h_um << " um, " << w.basins_opened << " maxima)\n";
    return 0;
}

const CommandRegistration reg({
    "watershed",
    "distance map -> label image (one region per bead)",
    R"(usage: tomodem watershed DISTANCE.tif --out LABELS.tif [--h-um H | --bead-radius-um R] [--voxel-um S]

Flooding from the h-maxima of the distance map (bucket queue, deterministic);
h defaults to 0.3 x the bead radius, itself estimated as 4 x the mean distance.
Labels are written 16-bit while they fit, else 32-bit float.)",
    run_watershed,
});

}  // namespace
}  // namespace tomodem::cli
