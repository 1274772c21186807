// tomodem render: bead lists on a voxel grid, and their symmetric differences.
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "command.hpp"
#include "progress_bar.hpp"
#include "tomodem/error.hpp"
#include "tomodem/io.hpp"
#include "tomodem/render.hpp"

namespace tomodem::cli {
namespace {

RenderGrid grid_from(Args& a) {
    const auto like = a.option("like");
    const auto dims = a.triple("grid");
    const auto voxel = a.triple("voxel-um");
    if (like) {
        RenderGrid g = grid_of_tiff(*like);
        if (voxel) g.spacing = {(*voxel)[0], (*voxel)[1], (*voxel)[2]};
        return g;
    }
    if (!dims || !voxel) throw InvalidInput("render: give the grid with --like STACK, or with --grid NX,NY,NZ and --voxel-um S");
    for (double v : *dims)
        if (v < 1 || v > 100000 || v != std::floor(v)) throw InvalidInput("render: --grid values must be integers from 1 to 100000");
    return {{static_cast<std::size_t>((*dims)[0]), static_cast<std::size_t>((*dims)[1]), static_cast<std::size_t>((*dims)[2])},
            {(*voxel)[0], (*voxel)[1], (*voxel)[2]}};
}

int run(Args& a) {
    const std::string beads_path = a.positional(0, "BEADS.csv");
    const std::string out = a.required("out");
    const auto against = a.option("against");
    const auto versus = a.option("versus");
    const bool binary = a.flag("binary");
    const double shell = a.number("shell-um", -1);
    const auto cut = a.number("cut-y-um");
    const Progress progress(terminal_progress(), "render");
    if (against && versus) throw InvalidInput("render: --against and --versus exclude each other");
    const BeadList beads = read_beads_csv(beads_path);

    if (against) {
        a.finish(1);
        std::filesystem::create_directories(out);
        const auto at = [&](const char* f) { return (std::filesystem::path(out) / f).string(); };
        const auto r = sphere_discrepancy(beads, *against, at("difference.tif"), shell, progress);
        std::ostringstream s;
        s << "id,r_um,sphere_voxels,missing_voxels,extra_voxels,discrepancy_um3,dr_est_um,dx_est_um\n";
        for (const auto& e : r.beads) {
            s << e.id << ',' << e.radius_um << ',' << e.sphere_voxels << ',' << e.missing_voxels << ',' << e.extra_voxels << ','
              << e.discrepancy_um3 << ',' << e.dr_est_um << ',' << e.dx_est_um << '\n';
        }
        write_file_atomic(at("discrepancy.csv"), s.str());
        nlohmann::json j;
        j["beads"] = r.beads.size();
        j["mean_discrepancy_um3"] = r.mean_discrepancy_um3;
        j["mean_relative_discrepancy"] = r.mean_relative_discrepancy;
        j["mean_dr_est_um"] = r.mean_dr_est_um;
        j["mean_dx_est_um"] = r.mean_dx_est_um;
        write_file_atomic(at("summary.json"), j.dump(2) + "\n");
        std::cout << "render: mean volume discrepancy " << r.mean_relative_discrepancy * 100 << "% of a bead, radius error estimate "
                  << r.mean_dr_est_um << " um, position " << r.mean_dx_est_um << " um; " << out << "/\n";
        return 0;
    }
    const RenderGrid grid = grid_from(a);
    if (versus) {
        a.finish(1);
        std::filesystem::create_directories(out);
        const auto at = [&](const char* f) { return (std::filesystem::path(out) / f).string(); };
        const BeadList other = read_beads_csv(*versus);
        const double y = cut.value_or(grid.dims.ny * grid.spacing.y / 2);
        const auto r = beads_difference(beads, other, grid, at("difference.tif"), at("cut.png"), y, progress);
        nlohmann::json j;
        j["only_first_voxels"] = r.only_first_voxels;
        j["only_second_voxels"] = r.only_second_voxels;
        j["both_voxels"] = r.both_voxels;
        j["difference_volume_um3"] = r.difference_volume_um3;
        j["cut_y_um"] = y;
        write_file_atomic(at("summary.json"), j.dump(2) + "\n");
        std::cout << "render: difference volume " << r.difference_volume_um3 << " um^3; " << out
                  << "/difference.tif, cut.png (grey both, red first only, blue second only)\n";
        return 0;
    }
    a.finish(1);
    render_beads(beads, grid, binary ? RenderKind::Binary : RenderKind::Labels, out, progress);
    std::cout << "render: " << beads.size() << " beads as " << (binary ? "binary" : "labels") << " into " << out << '\n';
    return 0;
}

const CommandRegistration reg({"render", "bead lists as label/binary stacks and their differences (Figs. 9, 14, 15)",
                               R"(usage:
  tomodem render BEADS.csv --like STACK.tif --out OUT.tif [--binary]
      the beads as a label stack (bead ids; 16-bit, 32-bit float above 65535)
      or --binary (0/255), on the grid of STACK (or --grid NX,NY,NZ --voxel-um S)
  tomodem render BEADS.csv --against BINARY.tif --out DIR [--shell-um W]
      spheres against the preprocessed binary image (Fig. 9): DIR/discrepancy.csv
      per bead (missing and extra voxels, volume discrepancy, the radius and
      position error estimates of eqs. (1)-(2)), DIR/difference.tif, summary.json
  tomodem render BEADS.csv --versus OTHER.csv --like STACK.tif --out DIR [--cut-y-um Y]
      two lists (simulation, experiment): DIR/difference.tif (128 first only,
      255 second only; Fig. 15 in ImageJ's 3D Project), DIR/cut.png (the
      vertical cut of Fig. 14), summary.json)",
                               run});

}  // namespace
}  // namespace tomodem::cli
