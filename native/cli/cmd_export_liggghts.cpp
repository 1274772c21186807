// tomodem export-liggghts SCENE.json --out DIR: the scene as a LIGGGHTS 3.8
// deck with the same contact law, container and phases (tomodem/liggghts.hpp,
// docs/liggghts.md).
#include <cstdio>

#include "command.hpp"
#include "tomodem/error.hpp"
#include "tomodem/liggghts.hpp"
#include "tomodem/scene.hpp"

namespace tomodem::cli {
namespace {

int run(Args& a) {
    const std::string scene_path = a.positional(0, "SCENE.json");
    const std::string out = a.required("out");
    LiggghtsExportOptions o;
    o.time_step_s = a.number("time-step-s", 0.0);
    if (o.time_step_s < 0) throw InvalidInput("--time-step-s: must be > 0");
    o.tolerance_rel = a.number("tolerance", o.tolerance_rel);
    if (!(o.tolerance_rel > 0)) throw InvalidInput("--tolerance: must be > 0");
    o.max_radius_bins = static_cast<int>(a.integer("max-bins", o.max_radius_bins));
    if (o.max_radius_bins < 1 || o.max_radius_bins > 4096) throw InvalidInput("--max-bins: must lie in 1..4096");
    o.circle_segments = static_cast<int>(a.integer("circle-segments", 0));
    if (o.circle_segments < 0 || o.circle_segments > 4096) throw InvalidInput("--circle-segments: must lie in 0..4096");
    a.finish(1);

    const Scene scene = read_scene_json(scene_path);
    LiggghtsExport x;
    try {
        x = export_liggghts(scene, out, o);
    } catch (const InvalidInput& e) {
        throw InvalidInput(scene_path + ": " + e.what());
    }
    const LiggghtsBinning& b = x.binning;
    std::printf("%s: %zu beads (%d frozen while closed), %zu radius bins -> %d atom types, %lld steps of %g s\n",
                out.c_str(), scene.beads.size(), x.n_frozen, b.bins.size(), b.n_types,
                static_cast<long long>(x.total_steps), x.time_step_s);
    std::printf("worst pair error: e_n %.3g %%, t_n %.3g %%, e_t %.3g %%, t_t %.3g %% (tolerance %.3g %%)\n",
                100 * b.max_error_e_n, 100 * b.max_error_t_n, 100 * b.max_error_e_t, 100 * b.max_error_t_t,
                100 * b.tolerance_rel);
    if (!b.within_tolerance) {
        std::fprintf(stderr,
                     "tomodem export-liggghts: warning: %d bins do not keep every pair within %.3g %% "
                     "(raise --max-bins; docs/liggghts.md)\n",
                     o.max_radius_bins, 100 * b.tolerance_rel);
    }
    std::printf("run: cd %s && mpirun -np 2 liggghts -in in.liggghts\n", out.c_str());
    return 0;
}

const CommandRegistration reg{
    Command{"export-liggghts", "write the scene as a LIGGGHTS 3.8 deck (MPI) with the same contact law",
            "usage: tomodem export-liggghts SCENE.json --out DIR [--time-step-s DT] [--tolerance REL]\n"
            "           [--max-bins N] [--circle-segments N]\n"
            "\n"
            "Writes DIR/in.liggghts (SI units: m, s, kg), DIR/beads.data, DIR/meshes/*.stl (cylinder,\n"
            "bottom plate with the hole, hole tube, shutter), DIR/README.md (how to run it with mpirun),\n"
            "DIR/export.json (radius bins, atom types, contact-law errors) and DIR/post/ for the dumps.\n"
            "\n"
            "  --time-step-s DT      integrate with DT instead of the scene's step (LIGGGHTS' velocity\n"
            "                        Verlet needs about t_n/400 for e_n within 30 %, see docs/liggghts.md)\n"
            "  --tolerance REL       every pair's e_n, t_n (and tangential) within REL (default 0.01)\n"
            "  --max-bins N          at most N radius bins (default 1024); types = bins + frozen + wall\n"
            "  --circle-segments N   polygon segments of the circular walls (default: facet sag <= 1 %\n"
            "                        of the smallest radius)\n"
            "\n"
            "Read the result back with `tomodem import-liggghts DIR/post/final.dump --out final.csv`.\n",
            run}};

}  // namespace
}  // namespace tomodem::cli
