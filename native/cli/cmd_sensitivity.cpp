// tomodem sensitivity SCENE.json --type I,II,III --eps-um 10:100:5 --replicates 2 --out DIR
#include <iostream>
#include <sstream>

#include "command.hpp"
#include "progress_bar.hpp"
#include "tomodem/error.hpp"
#include "tomodem/output_lock.hpp"
#include "tomodem/sensitivity.hpp"

namespace tomodem::cli {
namespace {

int run(Args& a) {
    const std::string scene_path = a.positional(0, "SCENE.json");
    const std::string out = a.required("out");
    SensitivityPlan plan;
    plan.types.clear();
    std::stringstream types(a.option("type").value_or("I,II,III"));
    for (std::string t; std::getline(types, t, ',');) plan.types.push_back(parse_perturbation_type(t));
    plan.eps_um = parse_eps_range(a.option("eps-um").value_or("10:100:5"));
    plan.replicates = static_cast<int>(a.integer("replicates", 2));
    SensitivityOptions o;
    o.workers = static_cast<int>(a.integer("workers", 0));
    o.restart = a.flag("restart");
    a.finish(1);
    const Scene scene = read_scene_json(scene_path);
    const OutputFolderLock lock(out, "sensitivity");  // one sweep per --out folder, also when resuming
    const std::size_t total = plan.types.size() * plan.eps_um.size() * plan.replicates;
    std::cerr << "sensitivity: " << total << " runs (" << plan.types.size() << " types x " << plan.eps_um.size()
              << " intensities x " << plan.replicates << " replicates) into " << out << "/\n";
    const auto r = run_sensitivity(scene, plan, out, o, Progress(terminal_progress(), "sensitivity"));
    std::cout << "sensitivity: " << r.runs_executed << " runs simulated, " << (r.runs.size() - r.runs_executed)
              << " resumed; " << out << "/runs.csv, eta_settle.png, eta_final.png, energy.png\n";
    return 0;
}

const CommandRegistration reg({"sensitivity", "the paper's sensitivity analysis: perturb, simulate, compare (Sec. V)",
                               R"(usage: tomodem sensitivity SCENE.json --out DIR [--type I,II,III] [--eps-um 10:100:5]
                           [--replicates 2] [--workers N] [--restart]

For every type, intensity and replicate, perturbs the scene's beads
(type I: radius noise, II: radius noise with zero mean volume change, III:
position noise; see tomodem perturb --help), simulates the perturbed scene
exactly like the unperturbed one and compares both by id after settling and
at the end (eta of eq. 7). Writes DIR/runs.csv, one row per finished run:
type,eps_um,replicate,eta_settle_um,eta_final_um,energy_J,jammed,discharged,redraws
and the plots eta_settle.png, eta_final.png (Fig. 16), energy.png (Fig. 17).
An interrupted sweep resumes where it stopped when run again with the same
--out; --restart discards the runs there.

  --eps-um A:B:S   intensities from A to B in steps of S (both ends), or a list A,B,C
  --workers N      simultaneous simulations (default: one per core))",
                               run});

}  // namespace
}  // namespace tomodem::cli
