// The distinct-element engine: soft spheres in the hourglass container
// (cylinder, bottom plane with a hole, hole tube, shutter) run through the
// phases of a Scene (Tsukahara et al., Phys. Rev. E 77, 061306 (2008), Sec. IV).
//
// Contact law (docs/dem.md): the linear spring-dashpot of the paper, with
// stiffness and damping taken per pair from the pair's effective mass so that
// every pair has exactly the requested normal restitution e_n and contact time
// t_n; a Cundall-Strack tangential spring-dashpot capped by Coulomb friction;
// rotation; gravity. The normal law of each contact is integrated exactly over
// a step (the damped oscillator's propagator, applied as velocity and position
// impulses split by mass, with sub-step entry and exit), so e_n and t_n hold at
// the user's step, where plain velocity Verlet over-damps (LIGGGHTS, LAMMPS).
//
// Usage:
//     tomodem::Scene scene = tomodem::read_scene_json("scene.json");
//     tomodem::SimulationResult r = tomodem::simulate(scene, {}, {});
//     if (r.jammed) ...; r.beads is the final state (same ids, fixed flags).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "tomodem/beads.hpp"
#include "tomodem/progress.hpp"
#include "tomodem/scene.hpp"

namespace tomodem {

// Energies of the system at one instant (joules). dissipated_J is cumulative
// since the start: the initial total minus the current total (kinetic +
// elastic + potential), less what left with discharged beads.
struct EnergySample {
    double time_s = 0.0;
    double kinetic_J = 0.0;    // translational + rotational, free beads
    double elastic_J = 0.0;    // normal and tangential springs
    double dissipated_J = 0.0;
    double potential_J = 0.0;  // -m g.x over free beads, relative to the origin
};

// What the observer sees: the state at an instant (beads in micrometres, same
// ids and order as the scene minus discharged beads).
struct SimulationSnapshot {
    double time_s = 0.0;
    std::int64_t step = 0;
    std::string phase;             // name of the phase running
    const BeadList* beads = nullptr;  // valid only during the callback
};

struct SimulationObserver {
    // Called at t = 0 and every scene.snapshot_every_s (if > 0), and at the end.
    std::function<void(const SimulationSnapshot&)> on_snapshot;
    // Called at t = 0, every SimulationOptions::energy_every_s, and at the end.
    std::function<void(const EnergySample&)> on_energy;
    // Called at the end of each phase with the state then.
    std::function<void(const SimulationSnapshot&)> on_phase_end;
};

struct SimulationOptions {
    int threads = 0;                 // 0: OpenMP's default
    bool allow_large_time_step = false;  // run even above largest_stable_time_step()
    double energy_every_s = 1e-3;    // energy sample interval (<= 0: start/end only)
    double skin_rel = 0.2;           // neighbour-list skin / mean radius
    // Threads are used only from this many contacts on: below it a step is
    // a few microseconds and thread synchronisation would cost more.
    int parallel_min_contacts = 3000;
    // Bead pairs four at a time in AVX2 lanes where the CPU has it; the same
    // bits as the scalar code (false: scalar only, for tests and benchmarks).
    bool vector_kernel = true;
    // With threads > 1: probe one thread against the team now and then and
    // run the faster (same bits either way); false: always the team.
    bool tune_threads = true;
    SimulationObserver observer;
};

struct PhaseSummary {
    std::string name;
    double max_displacement_um = 0.0;  // over beads present at its start and end
    int discharged = 0;                // beads that left during this phase
    BeadList beads;                    // state at its end
};

struct SimulationResult {
    BeadList beads;                    // final state (discharged beads removed)
    std::vector<std::int64_t> discharged_ids;  // in the order they left
    std::vector<PhaseSummary> phases;
    bool jammed = false;       // CONTRACT.md: open hole, last 20 ms quiet
    std::int64_t steps = 0;
    std::int64_t particle_steps = 0;   // sum over steps of the beads integrated
    std::int64_t team_steps = 0;       // steps the thread tuner ran on the team (speed only, not the result)
    double simulated_s = 0.0;
    double wall_s = 0.0;
    EnergySample final_energy;
    double max_overlap_rel = 0.0;          // largest overlap / smaller radius, final state
    double run_max_overlap_rel = 0.0;      // the same, over every step of the run
    double initial_max_overlap_rel = 0.0;  // the same, in the initial state
    double max_speed_m_s = 0.0;            // largest bead speed seen over the run
    double largest_stable_time_step_s = 0.0;
};

// Normal and tangential coefficients of one pair (SI units), derived from the
// material and the pair's effective masses: k = m (w_d^2 + a^2), gamma = 2 m a
// with w_d = pi / t and a = -ln(e) / t, so the damped oscillator has exactly
// restitution e and duration t whatever m.
struct ContactCoefficients {
    double k_n, gamma_n, k_t, gamma_t;
};
// m_eff: 1/(1/m_i + 1/m_j) (a wall or fixed bead: m_j infinite); the
// tangential effective mass is 2/7 of it for solid spheres (docs/dem.md).
ContactCoefficients contact_coefficients(const Material& m, double m_eff_kg);

// Tangential defaults (docs/dem.md): e_t = e_n and t_t = t_n, which gives
// k_t = 2/7 k_n, the classical ratio at which normal and tangential periods agree.
double tangential_restitution(const Material& m);
double tangential_contact_time_s(const Material& m);

// The largest step the engine accepts for this material (docs/dem.md); a larger
// scene time step is refused with this value in the message unless
// SimulationOptions::allow_large_time_step or the scene's allow_large_time_step.
double largest_stable_time_step(const Material& m);

// Checks a scene (finite values, positive radii, unique ids, every centre inside
// the container, phases of positive duration, a time step the engine can
// take) and throws InvalidInput naming the bead id or the key.
void validate_scene(const Scene& scene, const SimulationOptions& options = {});

// Runs every phase of the scene. Deterministic: the same scene gives the same
// result bit for bit whatever options.threads. Reports progress over the whole
// run (one stage per phase) and throws Cancelled when asked to stop.
SimulationResult simulate(const Scene& scene, const SimulationOptions& options = {},
                          const Progress& progress = {});

}  // namespace tomodem
