// tomodem simulate SCENE.json --out DIR: the DEM replay of a scene
// (CONTRACT.md); the work is tomodem::simulate_to_directory.
#include <cstdio>

#include "command.hpp"
#include "progress_bar.hpp"
#include "tomodem/dem_output.hpp"
#include "tomodem/error.hpp"
#include "tomodem/output_lock.hpp"
#include "tomodem/scene.hpp"

namespace tomodem::cli {
namespace {

int run_simulate(Args& args) {
    const std::string scene_path = args.positional(0, "SCENE.json");
    const std::string out = args.required("out");
    SimulationOptions opt;
    opt.threads = static_cast<int>(args.integer("threads", 0));
    if (opt.threads < 0) throw InvalidInput("--threads: must be >= 0 (0: all cores)");
    opt.allow_large_time_step = args.flag("allow-large-time-step");
    opt.energy_every_s = args.number("energy-every-s", opt.energy_every_s);
    opt.vector_kernel = !args.flag("scalar-kernel");
    const auto dt = args.number("time-step-s");
    args.finish(1);
    Scene scene = read_scene_json(scene_path);
    if (dt) scene.time_step_s = *dt;
    const OutputFolderLock lock(out, "simulate");  // one run per --out folder (docs/reliability.md)
    const SimulationResult r = simulate_to_directory(scene, out, opt, Progress(terminal_progress(), "simulate"));
    std::printf("%s: %zu beads, %lld steps, %.4g s simulated in %.3g s (%.3g million particle-steps/s); "
                "discharged %zu, %s; initial max overlap %.3g r\n",
                out.c_str(), r.beads.size(), static_cast<long long>(r.steps), r.simulated_s, r.wall_s,
                r.wall_s > 0 ? r.particle_steps / r.wall_s * 1e-6 : 0.0, r.discharged_ids.size(),
                r.jammed ? "jammed" : "not jammed", r.initial_max_overlap_rel);
    if (opt.threads != 1 && r.steps > 0)
        std::printf("%s: %.0f %% of the steps on the thread team (the rest on one thread, where that was faster)\n",
                    out.c_str(), 100.0 * static_cast<double>(r.team_steps) / static_cast<double>(r.steps));
    return 0;
}

const CommandRegistration reg({
    "simulate",
    "DEM replay of a scene: settle, open, discharge (writes final.csv, summary.json, ...)",
    "usage: tomodem simulate SCENE.json --out DIR [--threads T] [--allow-large-time-step]\n"
    "                        [--energy-every-s S] [--time-step-s DT] [--scalar-kernel]\n\n"
    "Runs the scene's phases with the linear spring-dashpot of the paper (docs/dem.md) and writes\n"
    "  DIR/final.csv          the final beads (same ids, velocities, fixed column)\n"
    "  DIR/<phase>.csv        the beads at the end of each phase\n"
    "  DIR/summary.json       jammed, discharged, steps, energies, overlaps, per-phase displacement\n"
    "  DIR/energy.csv         time_s,kinetic_J,elastic_J,dissipated_J,potential_J\n"
    "  DIR/snapshots/*.vtk    legacy VTK points with radius_um and id, every snapshot_every_s\n\n"
    "  --threads T              threads (0, the default: all cores); results do not depend on it\n"
    "  --allow-large-time-step  run even when time_step_s exceeds the largest stable step\n"
    "  --energy-every-s S       energy.csv sample interval (default 0.001 s)\n"
    "  --time-step-s DT         override the scene's time_step_s\n"
    "  --scalar-kernel          contacts one at a time, without the AVX2 pair kernel (same bytes;\n"
    "                           for comparing the two)",
    run_simulate,
});

}  // namespace
}  // namespace tomodem::cli
