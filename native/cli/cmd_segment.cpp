// tomodem segment: the whole bead detection chain (CONTRACT.md "Command line").
#include <iostream>

#include "command.hpp"
#include "progress_bar.hpp"
#include "tomodem/io.hpp"
#include "tomodem/output_lock.hpp"
#include "tomodem/segment.hpp"

namespace tomodem::cli {
namespace {

// Options shared by segment and preprocess: every estimate can be overridden.
void read_preprocess_options(Args& a, PreprocessOptions& p) {
    if (auto v = a.option("denoise")) p.denoise = parse_denoise_method(*v);
    if (auto v = a.number("sigma-um")) p.sigma_um = *v;
    if (auto v = a.number("noise-sigma")) p.noise_sigma = *v;
    if (auto v = a.number("threshold")) p.threshold = *v;
    if (auto v = a.number("layer-um")) p.layer_um = *v;
    if (auto v = a.number("bead-radius-um")) {
        if (!(*v > 0)) throw InvalidInput("--bead-radius-um must be positive");
        p.bead_radius_um = *v;
    }
    if (auto v = a.integer("open-radius")) p.open_radius_vox = static_cast<int>(*v);
    if (a.flag("keep-bubbles")) p.fill_bubbles = false;
    if (a.flag("no-splash-mask")) p.splash_mask = false;
    if (a.flag("no-wall")) p.exclude_wall = false;
    if (auto v = a.number("wall-margin-um")) p.wall_margin_um = *v;
    if (auto v = a.option("container")) p.container = read_container_json(*v);
}

int run_segment(Args& a) {
    const std::string in = a.positional(0, "TOMOGRAM");
    const std::string out = a.required("out");
    SegmentOptions o;
    o.voxel_um = a.triple("voxel-um");
    o.downsample = static_cast<int>(a.integer("downsample", 0));
    o.threads = static_cast<int>(a.integer("threads", 0));
    if (o.threads < 0) throw InvalidInput("--threads must be >= 0");
    read_preprocess_options(a, o.preprocess);
    if (auto v = a.number("h-um")) o.h_um = *v;
    if (a.flag("no-refine")) o.refine = false;
    if (a.flag("no-ring-correction")) o.ring_correction = false;
    if (a.flag("coarse-start")) o.coarse_start = 1;
    if (a.flag("no-coarse-start")) o.coarse_start = 0;
    if (a.flag("no-recover")) o.recover_missed = false;
    const auto report = a.option("report");
    const auto stages = a.option("stages-out");
    o.keep_stages = stages.has_value();
    a.finish(1);
    const auto stages_lock = stages ? std::make_unique<OutputFolderLock>(*stages, "segment") : nullptr;
    SegmentResult r = segment_file(in, o, Progress(terminal_progress(), "segment"));
    write_beads_csv(out, r.beads);
    if (stages) write_segment_stages(*stages, r);
    if (report) write_file_atomic(*report, to_json(r.report).dump(2) + "\n");
    for (const auto& w : r.report.warnings) std::cerr << "segment: warning: " << w << "\n";
    const auto& c = r.report.fit;
    std::cerr << "segment: " << r.beads.size() << " beads (" << c.merged << " merged, " << c.split << " split, "
              << c.flagged << " flagged) in " << r.report.wall_s << " s, peak " << r.report.peak_rss_mb << " MB\n";
    return 0;
}

const CommandRegistration reg({
    "segment",
    "find the beads of a tomograph: TOMOGRAM -> BEADS.csv",
    R"(usage: tomodem segment TOMOGRAM --out BEADS.csv [options]

Runs the whole detection chain: preprocess (denoise, per-layer threshold,
wall exclusion, clean-up), exact distance map, watershed, sphere fit with
merge / split / flags, sub-voxel refinement at full resolution (docs/detection.md).
TOMOGRAM is a TIFF stack or a folder of single-slice TIFFs in name order.

  --out BEADS.csv          bead list (CONTRACT.md), written atomically
  --voxel-um S|SX,SY,SZ    voxel size; overrides the TIFF calibration (required
                           when the TIFF has none: segment never guesses it)
  --downsample K           detect at 1/K scale (block means), refine at full
                           resolution; default automatic (1 up to 100 M voxels,
                           never below 8 voxels of bead radius while memory allows;
                           a smaller radius is warned about on stderr and in the report)
  --threads T              threads (default: all cores)
  --report REPORT.json     counts, every estimate, timings and peak memory per stage
  --stages-out DIR         DIR/binary.tif, DIR/distance.tif, DIR/labels.tif,
                           DIR/splash_mask.tif (voxels the refinement left out)
  --no-refine              keep the detection-scale fit (no sub-voxel refinement)
  --no-splash-mask         refine on every voxel, splashes included (by default
                           the voxels bright splashes lift are left out of the fits)
  --no-ring-correction     refine on the image as read (by default ring artifacts
                           are measured at the detection scale and taken out first)
  --coarse-start, --no-coarse-start
                           with K > 1: fit each bead on the 1/K image first, so the
                           full-resolution rounds start from that fit, or start them
                           from the detection (default: coarse start where the bead
                           radius at 1/K is below 8 voxels)
  --no-recover             do not look for missed beads after the refinement (by
                           default glass no refined bead covers, in bead-sized
                           pieces, is fitted as beads the detection missed)
Overrides of the estimates (all estimated from the image by default):
  --denoise gaussian|median|bilateral|none   --sigma-um S   --noise-sigma G
  --threshold G (one gray threshold)   --layer-um L (0: one global threshold)
  --bead-radius-um R   --h-um H (watershed h)   --open-radius N (voxels)
  --keep-bubbles   --no-wall   --wall-margin-um M   --container CONTAINER.json)",
    run_segment,
});

}  // namespace

void read_preprocess_options_for_cli(Args& a, PreprocessOptions& p) { read_preprocess_options(a, p); }

}  // namespace tomodem::cli
