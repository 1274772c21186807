// The sensitivity analysis of Tsukahara et al. 2008, Sec. V: how much does the
// outcome of the hourglass simulation change when the bead list is perturbed
// as a fitting error would (types I, II, III of tomodem/perturb.hpp)?
//
// For each type, intensity epsilon and replicate, the perturbed bead list is
// simulated exactly like the unperturbed one (every phase of the scene), and
// compared by id with the unperturbed run after settling and at the end:
// eta of eq. (7), sqrt(sum |x_ref - x_pert|^2) over beads present in both. The
// perturbation energy E(epsilon) is the elastic energy the perturbation stores
// in the contacts at t = 0 (the engine's first energy sample).
//
// Runs are independent and go to a pool of worker threads, one simulation per
// thread; DIR/runs.csv gets one row per finished run, flushed as it finishes,
// and an interrupted sweep resumes without redoing finished runs. At the end
// the file is rewritten in sweep order, so its bytes do not depend on the
// number of threads.
//
//   SensitivityPlan plan{{PerturbationType::I}, {10, 20}, 2};
//   auto sweep = tomodem::run_sensitivity(scene, plan, "out/sens", {}, {});
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "tomodem/perturb.hpp"
#include "tomodem/progress.hpp"
#include "tomodem/scene.hpp"

namespace tomodem {

struct SensitivityPlan {
    std::vector<PerturbationType> types{PerturbationType::I, PerturbationType::II, PerturbationType::III};
    std::vector<double> eps_um;   // each > 0
    int replicates = 2;
};

// "10:100:5" -> 10, 15, ..., 100 (both ends included); "10,20,50" -> a list.
std::vector<double> parse_eps_range(const std::string& text);

struct SensitivityRun {
    PerturbationType type = PerturbationType::I;
    double eps_um = 0.0;
    int replicate = 0;
    double eta_settle_um = 0.0;
    double eta_final_um = 0.0;
    double energy_J = 0.0;     // elastic energy at t = 0 of the perturbed list
    bool jammed = false;
    int discharged = 0;
    std::size_t redraws = 0;
};

struct SensitivityOptions {
    int workers = 0;        // simultaneous simulations; 0: the hardware threads
    bool restart = false;   // ignore (and replace) the runs already in DIR
};

struct SensitivityResult {
    std::vector<SensitivityRun> runs;   // in sweep order: type, eps, replicate
    double reference_energy_J = 0.0;    // elastic energy at t = 0 of the unperturbed list
    bool reference_jammed = false;
    int runs_executed = 0;              // this call (the rest were resumed)
};

// The seed of one run: a hash of the scene seed, the type, epsilon and
// the replicate, so a run's perturbation never depends on the others.
std::uint64_t sensitivity_seed(std::uint64_t scene_seed, PerturbationType type, double eps_um, int replicate);

// Runs (or resumes) the sweep into dir: runs.csv, reference_settle.csv,
// reference_final.csv, sweep.json and the plots eta_settle.png, eta_final.png,
// energy.png. Throws InvalidInput if dir holds a sweep of another scene or
// plan, unless options.restart.
SensitivityResult run_sensitivity(const Scene& scene, const SensitivityPlan& plan, const std::string& dir,
                                  const SensitivityOptions& options = {}, const Progress& progress = {});

}  // namespace tomodem
