#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "tomodem/dem_output.hpp"
#include "tomodem/error.hpp"
#include "tomodem/io.hpp"

namespace tomodem {

namespace {

std::string num(double v) {
    char b[40];
    std::snprintf(b, sizeof b, "%.12g", v);
    return b;
}

}  // namespace

std::string format_energy_csv(const std::vector<EnergySample>& samples) {
    std::string s = "time_s,kinetic_J,elastic_J,dissipated_J,potential_J\n";
    for (const EnergySample& e : samples) {
        s += num(e.time_s) + ',' + num(e.kinetic_J) + ',' + num(e.elastic_J) + ',' + num(e.dissipated_J) + ',' +
             num(e.potential_J) + '\n';
    }
    return s;
}

std::string format_vtk_beads(const BeadList& beads, double time_s) {
    std::ostringstream o;
    const std::size_t n = beads.size();
    o << "# vtk DataFile Version 3.0\nTomoDEM beads at t = " << num(time_s) << " s (micrometres)\nASCII\n"
      << "DATASET POLYDATA\nPOINTS " << n << " double\n";
    for (const Bead& b : beads) o << num(b.centre_um[0]) << ' ' << num(b.centre_um[1]) << ' ' << num(b.centre_um[2]) << '\n';
    o << "VERTICES " << n << ' ' << 2 * n << '\n';
    for (std::size_t i = 0; i < n; ++i) o << "1 " << i << '\n';
    o << "POINT_DATA " << n << "\nSCALARS radius_um double 1\nLOOKUP_TABLE default\n";
    for (const Bead& b : beads) o << num(b.radius_um) << '\n';
    o << "SCALARS id long 1\nLOOKUP_TABLE default\n";
    for (const Bead& b : beads) o << b.id << '\n';
    o << "SCALARS fixed int 1\nLOOKUP_TABLE default\n";
    for (const Bead& b : beads) o << (b.fixed ? 1 : 0) << '\n';
    o << "VECTORS velocity_um_s double\n";
    for (const Bead& b : beads) {
        o << num(b.velocity_um_s[0]) << ' ' << num(b.velocity_um_s[1]) << ' ' << num(b.velocity_um_s[2]) << '\n';
    }
    return o.str();
}

std::string format_summary_json(const SimulationResult& r, const Scene& scene) {
    nlohmann::ordered_json j;
    j["jammed"] = r.jammed;
    j["discharged"] = r.discharged_ids.size();
    j["steps"] = r.steps;
    j["simulated_s"] = r.simulated_s;
    j["wall_s"] = r.wall_s;
    j["kinetic_energy_J"] = r.final_energy.kinetic_J;
    j["max_overlap_rel"] = r.max_overlap_rel;
    j["initial_max_overlap_rel"] = r.initial_max_overlap_rel;
    nlohmann::ordered_json phases = nlohmann::ordered_json::array();
    for (const PhaseSummary& p : r.phases) {
        nlohmann::ordered_json q;
        q["name"] = p.name;
        q["max_displacement_um"] = p.max_displacement_um;
        q["discharged"] = p.discharged;
        phases.push_back(q);
    }
    j["phases"] = phases;
    j["elastic_energy_J"] = r.final_energy.elastic_J;
    j["dissipated_energy_J"] = r.final_energy.dissipated_J;
    j["potential_energy_J"] = r.final_energy.potential_J;
    j["run_max_overlap_rel"] = r.run_max_overlap_rel;
    j["max_speed_m_s"] = r.max_speed_m_s;
    j["beads"] = r.beads.size();
    j["time_step_s"] = scene.time_step_s;
    j["largest_stable_time_step_s"] = r.largest_stable_time_step_s;
    j["particle_steps_per_s"] = r.wall_s > 0 ? static_cast<double>(r.particle_steps) / r.wall_s : 0.0;
    j["discharged_ids"] = r.discharged_ids;
    return j.dump(2) + "\n";
}

SimulationResult simulate_to_directory(const Scene& scene, const std::string& dir, const SimulationOptions& options,
                                       const Progress& progress) {
    namespace fs = std::filesystem;
    validate_scene(scene, options);
    std::error_code ec;
    fs::create_directories(fs::path(dir) / "snapshots", ec);
    if (ec) throw IoError(dir + ": cannot create the output folder (" + ec.message() + ")");

    SimulationOptions opt = options;
    std::vector<EnergySample> energy;
    int snapshot_index = 0;
    opt.observer.on_energy = [&](const EnergySample& e) {
        energy.push_back(e);
        if (options.observer.on_energy) options.observer.on_energy(e);
    };
    opt.observer.on_snapshot = [&](const SimulationSnapshot& s) {
        char name[64];
        std::snprintf(name, sizeof name, "snapshot_%06d.vtk", snapshot_index++);
        write_file_atomic((fs::path(dir) / "snapshots" / name).string(), format_vtk_beads(*s.beads, s.time_s));
        if (options.observer.on_snapshot) options.observer.on_snapshot(s);
    };
    opt.observer.on_phase_end = [&](const SimulationSnapshot& s) {
        write_beads_csv((fs::path(dir) / (s.phase + ".csv")).string(), *s.beads, {true, true});
        if (options.observer.on_phase_end) options.observer.on_phase_end(s);
    };
    SimulationResult r = simulate(scene, opt, progress);
    write_file_atomic((fs::path(dir) / "energy.csv").string(), format_energy_csv(energy));
    write_beads_csv((fs::path(dir) / "final.csv").string(), r.beads, {true, true});
    write_file_atomic((fs::path(dir) / "summary.json").string(), format_summary_json(r, scene));
    return r;
}

}  // namespace tomodem
