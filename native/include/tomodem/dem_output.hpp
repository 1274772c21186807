// The files of a simulation (CONTRACT.md, `./tomodem simulate SCENE.json --out DIR`):
// DIR/final.csv, DIR/<phase>.csv at the end of each phase, DIR/summary.json,
// DIR/energy.csv (time_s,kinetic_J,elastic_J,dissipated_J,potential_J) and
// DIR/snapshots/snapshot_NNNNNN.vtk (legacy VTK polydata, for ParaView: one
// vertex per bead at its centre in micrometres, point data radius_um, id,
// velocity_um_s, fixed; show them with a Glyph filter scaled by radius_um).
// Every file is written atomically; the same scene gives the same bytes
// whatever the thread count, except summary.json's wall_s.
//     SimulationResult r = tomodem::simulate_to_directory(scene, "out/sim", {}, {});
#pragma once

#include <string>

#include "tomodem/dem.hpp"

namespace tomodem {

// Runs simulate() and writes every output under dir (created if missing).
// The observer of options is called as well, after the files' own.
SimulationResult simulate_to_directory(const Scene& scene, const std::string& dir,
                                       const SimulationOptions& options = {}, const Progress& progress = {});

std::string format_summary_json(const SimulationResult& r, const Scene& scene);
std::string format_vtk_beads(const BeadList& beads, double time_s);
std::string format_energy_csv(const std::vector<EnergySample>& samples);

}  // namespace tomodem
