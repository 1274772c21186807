// tomodem refine: sub-voxel refinement of a bead list on the gray tomograph
// alone (or of one bead, the editor's re-fit); tomodem/spheres.hpp.
#include <algorithm>
#include <iostream>

#include "command.hpp"
#include "progress_bar.hpp"
#include "tomodem/bead_edit.hpp"
#include "tomodem/io.hpp"

namespace tomodem::cli {
namespace {

int run_refine(Args& a) {
    const std::string in = a.positional(0, "BEADS.csv");
    const std::string out = a.required("out");
    const std::string gray = a.required("gray");
    const auto voxel = a.triple("voxel-um");
    const auto container = a.option("container");
    const auto id = a.integer("id");
    const auto det = a.number("detection-voxel-um");
    const long long rounds = a.integer("rounds", RefineOptions{}.rounds);
    const int threads = static_cast<int>(a.integer("threads", 0));
    a.finish(1);
    if (id && *id <= 0) throw InvalidInput("--id " + std::to_string(*id) + ": bead ids are positive");
    if (rounds < 1 || rounds > 10) throw InvalidInput("--rounds " + std::to_string(rounds) + ": 1 to 10 passes");
    if (threads < 0) throw InvalidInput("--threads must be >= 0");
    Spacing s;
    if (voxel) {
        for (double v : *voxel)
            if (!(v > 0)) throw InvalidInput("--voxel-um: voxel sizes must be positive");
        s = Spacing{(*voxel)[0], (*voxel)[1], (*voxel)[2]};
    } else {
        const TiffStackInfo info = read_tiff_info(gray);
        if (!info.has_calibration)
            throw InvalidInput(gray + ": the TIFF has no voxel size calibration; give it with --voxel-um S (or SX,SY,SZ)");
        s = info.spacing;
    }
    BeadList beads = read_beads_csv(in);
    if (id && std::none_of(beads.begin(), beads.end(), [&](const Bead& b) { return b.id == *id; }))
        throw InvalidInput(in + ": no bead with id " + std::to_string(*id) + " (--id)");
    RefineOptions o;
    o.rounds = static_cast<int>(rounds);
    o.threads = threads;
    if (det) {
        if (!(*det > 0)) throw InvalidInput("--detection-voxel-um must be positive");
        o.detection_voxel_um = *det;
    }
    if (container) o.container = read_container_json(*container);
    const Progress p(terminal_progress(), "refine");
    const RefineReport r = id ? refine_one_bead_from_tiff(gray, s, beads, *id, o, p)
                              : refine_beads_from_tiff(gray, s, beads, o, p);
    write_beads_csv(out, beads);
    std::cerr << "refine: " << r.refined << " refined, " << r.failed << " kept (fit failed), mean shift "
              << r.mean_shift_um << " um, mean dr " << r.mean_dr_um << " um\n";
    return 0;
}

const CommandRegistration reg({
    "refine",
    "sub-voxel refinement of beads on the gray tomograph: BEADS.csv -> OUT.csv",
    R"(usage: tomodem refine BEADS.csv --gray TOMOGRAM --out OUT.csv [--id ID] [--container CONTAINER.json]
                      [--voxel-um S|SX,SY,SZ] [--detection-voxel-um D] [--rounds N] [--threads T]

Fits centre and radius of every bead to the full-resolution gray image (the
blurred-ball model with the phase-contrast fringe, robust Levenberg-Marquardt,
neighbours modelled; docs/detection.md), reading TOMOGRAM by slabs.
  --id ID        refine bead ID only, on its own block, its neighbours held
                 at their listed fits (the bead editor's re-fit); every other
                 bead is written unchanged
  --container    excludes the voxels near the container wall
  --voxel-um     overrides the TIFF calibration (required without one)
  --detection-voxel-um D   voxel size the beads were found at (sets the shell)
  --rounds N     passes (default 3)     --threads T (default: all cores)
A bead whose fit fails keeps its values (counted on stderr). Every column of
BEADS.csv other than the centre, radius and quality is kept.)",
    run_refine,
});

}  // namespace
}  // namespace tomodem::cli
