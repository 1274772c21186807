// LIGGGHTS 3.8 export and import (issue 9): hands a TomoDEM scene to LIGGGHTS
// (MPI, domain decomposition) with the same contact law, container and phases,
// and reads its dumps back into the bead list of the contract.
//
// Contact law. TomoDEM gives every pair the scene's restitution e and contact
// time t exactly: k = m_eff (pi^2 + ln^2 e) / t^2, gamma = -2 m_eff ln(e) / t
// (docs/dem.md; Tsukahara et al., Phys. Rev. E 77, 061306 (2008), Sec. IV).
// LIGGGHTS' `hooke/stiffness` model takes k_n, k_t per pair of atom *types*
// and multiplies gamma_n, gamma_t by the pair's actual m_eff (LIGGGHTS
// normal_model_hooke_stiffness.h, absolute_damping off). So the damping rate
// a = gamma/(2 m) is exact for every pair, and only k/m_eff is off where a
// pair's m_eff differs from the one its types were designed for. The export
// therefore bins the radii into types such that, for every pair the scene can
// form (bead-bead, bead-frozen bead, bead-wall), e and t stay within a
// tolerance, and reports the worst error (docs/liggghts.md explains why a small
// e makes this demanding: d ln e / ln e = -(1 + ln^2 e / pi^2) / 2 * d m / m).
//
// Usage:
//     tomodem::LiggghtsExport x = tomodem::export_liggghts(scene, "deck/");
//     // cd deck && mpirun -np 2 liggghts -in in.liggghts
//     tomodem::LiggghtsDumpFrame f = tomodem::read_liggghts_dump("deck/post/final.dump");
//     tomodem::write_beads_csv("final.csv", f.beads);
#pragma once

#include <cstdint>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "tomodem/beads.hpp"
#include "tomodem/scene.hpp"

namespace tomodem {

struct LiggghtsExportOptions {
    // Every pair's e_n, t_n, e_t, t_t within this relative error of the scene's.
    double tolerance_rel = 0.01;
    // Cap on radius bins (the deck's per-type-pair tables grow as types^2).
    // When the tolerance needs more, the bins are chosen to minimise the worst
    // error with this many, and the report says the tolerance is not met.
    int max_radius_bins = 1024;
    // > 0: integrate with this step instead of the scene's (e.g. 1e-6 s, where
    // LIGGGHTS' velocity Verlet resolves the contact; see docs/liggghts.md).
    double time_step_s = 0.0;
    // Polygon segments of the circular walls; 0: chosen so the facet sag is at
    // most 1% of the smallest bead radius (and at least 48).
    int circle_segments = 0;
    // Extra cylinder height above the highest bead, in largest radii.
    double headroom_radii = 10.0;
};

// One radius bin: its free-bead atom type and, if some of its beads start
// frozen (below the bottom plane in a closed phase), their atom type.
struct LiggghtsRadiusBin {
    int type = 0;
    int frozen_type = 0;  // 0: no frozen bead in this bin
    double r_min_um = 0.0, r_max_um = 0.0;
    int n_beads = 0, n_frozen = 0;
};

// Relative errors of the damped oscillator of a pair whose stiffness was
// designed for effective mass m_design when its actual effective mass is
// mass_ratio * m_design (damping rate exact, as in hooke/stiffness).
struct OscillatorError {
    double restitution_rel = 0.0;   // |e'/e - 1|
    double contact_time_rel = 0.0;  // |t'/t - 1|
};
OscillatorError binned_oscillator_error(double restitution, double contact_time_s, double mass_ratio);

struct LiggghtsBinning {
    std::vector<LiggghtsRadiusBin> bins;  // by increasing radius
    std::vector<int> bead_type;           // atom type of each scene bead at t = 0
    std::vector<int> bead_bin;            // bin index of each scene bead
    int n_types = 0;                      // bins + frozen bins + 1 wall type
    int wall_type = 0;
    // Per type pair (row-major n_types x n_types, symmetric), SI units in
    // LIGGGHTS' hooke/stiffness conventions: k in N/m, gamma in 1/s (LIGGGHTS
    // multiplies it by the pair's m_eff).
    std::vector<double> k_n, k_t, gamma_n, gamma_t;
    // Worst relative error over every pair of beads (and bead-wall) present.
    double max_error_e_n = 0.0, max_error_t_n = 0.0, max_error_e_t = 0.0, max_error_t_t = 0.0;
    double tolerance_rel = 0.0;
    bool within_tolerance = false;
    double mass_ratio_limit = 0.0;  // design m_eff within this factor of every actual one
};

// Tangential defaults of docs/dem.md (e_t = e_n, t_t = t_n when unset).
double liggghts_tangential_restitution(const Material& m);
double liggghts_tangential_contact_time_s(const Material& m);

// Bins the radii and computes the per-type-pair table. Beads listed in
// frozen (scene order) get their bin's frozen type.
LiggghtsBinning bin_radii_for_liggghts(const Scene& scene, const std::vector<bool>& frozen,
                                       const LiggghtsExportOptions& options = {});

// Beads immobilised by the first closed phase: centre below the bottom plane
// (CONTRACT.md, "hole": "closed"). All false when the first phase is open.
std::vector<bool> initially_frozen_beads(const Scene& scene);

struct LiggghtsExport {
    LiggghtsBinning binning;
    std::vector<std::string> files;  // written, relative to the deck folder
    std::int64_t total_steps = 0;
    std::int64_t snapshot_every_steps = 0;  // 0: no periodic dump
    double time_step_s = 0.0;
    int n_frozen = 0;
    int circle_segments = 0;
    double facet_sag_um = 0.0;  // largest distance of a circular wall's facet inside its circle
};

// Checks the scene (finite values, positive radii, unique ids, centres inside
// the container, positive durations, closed phases only before the first open
// one) and writes the deck into dir (created if missing): in.liggghts,
// beads.data, meshes/*.stl, README.md, export.json, post/. Every file is
// written atomically. Throws InvalidInput naming the bead id or key.
LiggghtsExport export_liggghts(const Scene& scene, const std::string& dir, const LiggghtsExportOptions& options = {});

// One frame of a LIGGGHTS/LAMMPS custom dump, converted to the contract's
// units (micrometres, um/s). Needs columns id, x, y, z and radius (or
// diameter); reads vx vy vz and omegax omegay omegaz when present.
struct LiggghtsDumpFrame {
    std::int64_t timestep = 0;
    BeadList beads;          // by increasing id
    int frames_in_file = 0;  // frames seen while reading
};

// The last frame, or the frame of the given timestep (InvalidInput listing
// the timesteps present if it is missing). Every malformed line is reported
// as "<name> line N: ...". length_unit_m: metres per dump length unit (1 for
// the exported decks, which use SI units).
LiggghtsDumpFrame read_liggghts_dump(const std::string& path, std::optional<std::int64_t> timestep = std::nullopt,
                                     double length_unit_m = 1.0);
LiggghtsDumpFrame parse_liggghts_dump(std::istream& in, const std::string& name,
                                      std::optional<std::int64_t> timestep = std::nullopt, double length_unit_m = 1.0);

// Copies status, flag_reason, quality and shape from reference beads of the
// same id (a simulation keeps provenance, CONTRACT.md); returns how many
// beads had no reference.
int carry_bead_provenance(BeadList& beads, const BeadList& reference);

}  // namespace tomodem
