// tomodem split: one under-segmented bead into K, re-detected on its region
// of the tomograph only (the bead editor's split; tomodem/bead_edit.hpp).
#include <algorithm>
#include <iostream>

#include "command.hpp"
#include "progress_bar.hpp"
#include "tomodem/bead_edit.hpp"
#include "tomodem/io.hpp"

namespace tomodem::cli {
namespace {

// The voxel size: --voxel-um, else the TIFF's calibration; never guessed.
Spacing spacing_of(const std::string& image, const std::optional<std::array<double, 3>>& voxel) {
    if (voxel) {
        for (double v : *voxel)
            if (!(v > 0)) throw InvalidInput("--voxel-um: voxel sizes must be positive");
        return Spacing{(*voxel)[0], (*voxel)[1], (*voxel)[2]};
    }
    const TiffStackInfo info = read_tiff_info(image);
    if (!info.has_calibration)
        throw InvalidInput(image + ": the TIFF has no voxel size calibration; give it with --voxel-um S (or SX,SY,SZ)");
    return info.spacing;
}

int run_split(Args& a) {
    const std::string in = a.positional(0, "BEADS.csv");
    const std::string out = a.required("out");
    const std::string image = a.required("image");
    const auto id = a.integer("id");
    if (!id) throw InvalidInput("--id: the id of the bead to split is required");
    const long long k = a.integer("k", 2);
    const auto voxel = a.triple("voxel-um");
    const auto container = a.option("container");
    const bool no_refine = a.flag("no-refine");
    a.finish(1);
    if (*id <= 0) throw InvalidInput("--id " + std::to_string(*id) + ": bead ids are positive");
    if (k < 2 || k > 64) throw InvalidInput("--k " + std::to_string(k) + ": a split makes 2 to 64 beads");
    const BeadList beads = read_beads_csv(in);
    if (id && std::none_of(beads.begin(), beads.end(), [&](const Bead& b) { return b.id == *id; }))
        throw InvalidInput(in + ": no bead with id " + std::to_string(*id) + " (--id)");
    SplitOptions o;
    o.refine = !no_refine;
    if (container) o.container = read_container_json(*container);
    const SplitResult r = split_bead_from_tiff(image, spacing_of(image, voxel), beads, *id, static_cast<int>(k), o,
                                               Progress(terminal_progress(), "split"));
    write_beads_csv(out, r.parts);
    std::cerr << "split: bead " << *id << " into " << r.parts.size() << " (" << r.report.method;
    if (r.report.method == "watershed") std::cerr << ", h " << r.report.h_um << " um";
    std::cerr << ", " << r.report.refined << " refined)\n";
    return 0;
}

const CommandRegistration reg({
    "split",
    "split one bead into K on its region of the tomograph: BEADS.csv -> PARTS.csv",
    R"(usage: tomodem split BEADS.csv --id ID --k K --image TOMOGRAM --out PARTS.csv
                     [--voxel-um S|SX,SY,SZ] [--container CONTAINER.json] [--no-refine]

Re-runs detection on the region of bead ID only (a block of about 2.2 bead
radii around it, read from TOMOGRAM by slabs): preprocess, distance map,
watershed with a decreasing h until the regions nearest to this bead (not to
one of its neighbours in BEADS.csv) number exactly K, else K-means on its
voxels; fits each part's sphere and refines it on the gray block.
  --out PARTS.csv    the K beads (status split): the first keeps ID, the
                     others take the next free ids of BEADS.csv
  --k K              number of parts (2..64, default 2)
  --voxel-um         overrides the TIFF calibration (required without one)
  --container        excludes the glass outside the container (the wall)
  --no-refine        keep the volume-equivalent spheres of the parts
Fails, writing nothing, for an unknown id, a bead outside the image, a region
without glass, or a region that does not hold K plausible beads.)",
    run_split,
});

}  // namespace
}  // namespace tomodem::cli
