// tomodem preprocess: gray tomograph -> binary glass/air image (CONTRACT.md).
#include <iostream>

#include "command.hpp"
#include "progress_bar.hpp"
#include "tomodem/io.hpp"
#include "tomodem/segment.hpp"

namespace tomodem::cli {

void read_preprocess_options_for_cli(Args& a, PreprocessOptions& p);  // cmd_segment.cpp

namespace {

int run_preprocess(Args& a) {
    const std::string in = a.positional(0, "TOMOGRAM");
    const std::string out = a.required("out");
    const auto voxel = a.triple("voxel-um");
    const int k = static_cast<int>(a.integer("downsample", 1));
    PreprocessOptions p;
    read_preprocess_options_for_cli(a, p);
    const auto report = a.option("report");
    a.finish(1);
    TiffSlabReader reader(in);
    Spacing s = reader.info().spacing;
    if (voxel) s = Spacing{(*voxel)[0], (*voxel)[1], (*voxel)[2]};
    else if (!reader.info().has_calibration)
        throw InvalidInput(in + ": the TIFF has no voxel size calibration; give it with --voxel-um");
    Volume<float> g = reader.read_slab<float>(0, reader.info().dims.nz);
    g.set_spacing(s);
    if (k != 1) g = downsample_mean(g, k);
    const PreprocessResult r = preprocess(g, p, Progress(terminal_progress(), "preprocess"));
    write_tiff(out, r.binary);
    if (report) write_file_atomic(*report, to_json(r.report).dump(2) + "\n");
    std::cerr << "preprocess: noise " << r.report.noise_sigma << " gray, levels " << r.report.levels.void_level << " / "
              << r.report.levels.glass_level << ", bead radius ~" << r.report.bead_radius_um << " um, wall "
              << (r.report.wall.found ? "found" : "not found") << "\n";
    for (const auto& n : r.report.notes) std::cerr << "preprocess: " << n << "\n";
    return 0;
}

const CommandRegistration reg({
    "preprocess",
    "gray tomograph -> binary glass/air stage image",
    R"(usage: tomodem preprocess TOMOGRAM --out BINARY.tif [options]

Denoise, find and exclude the container wall, threshold each z-layer at the
midpoint of its own air and glass levels, open, remove splashes, fill
bubbles. Writes an 8-bit 0/255 calibrated stack.
  --voxel-um S|SX,SY,SZ   voxel size (overrides the TIFF calibration)
  --downsample K          work at 1/K scale
  --report REPORT.json    every estimate
  and the estimate overrides of `tomodem segment --help`.)",
    run_preprocess,
});

}  // namespace
}  // namespace tomodem::cli
