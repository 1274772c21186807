// Microstructure of a bead packing, the paper's subject (Tsukahara et al. 2008,
// Sec. I and IV): radius distribution, packing fraction profiles along the
// container axis and against the distance from the wall (the wall's layering),
// coordination numbers from contacts within a stated gap, and the contact
// network. Volumes are integrated exactly along the axis (spherical slabs) and
// by 32-point Gauss-Legendre quadrature of exact disk-annulus areas across it.
//
//   auto m = tomodem::analyse_microstructure(beads, container, {});
//   m.axial.packing_fraction[i] at height m.axial.position_um[i] above the bottom
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "tomodem/beads.hpp"
#include "tomodem/container.hpp"

namespace tomodem {

struct MicrostructureOptions {
    double contact_gap_um = -1.0;   // < 0: 2% of the mean radius
    double axial_bin_um = -1.0;     // < 0: a quarter of the mean radius
    double wall_bin_um = -1.0;      // < 0: a twentieth of the mean radius
    int radius_bins = 0;            // 0: Freedman-Diaconis rule
    // Height range (above the bottom plane, along the axis) of the wall profile,
    // the coordination statistics and the bulk packing fraction; < 0: from two
    // mean diameters above the bottom to two below the highest bead.
    double core_from_um = -1.0, core_to_um = -1.0;
    double nominal_mean_um = 0.0, nominal_sd_um = 0.0;  // 0: none drawn
};

struct Profile {
    std::vector<double> position_um;       // bin centres
    std::vector<double> packing_fraction;
};

struct Contact {
    std::int64_t id_a = 0, id_b = 0;
    double gap_um = 0.0;  // negative: overlap
};

struct Microstructure {
    double mean_radius_um = 0.0, sd_radius_um = 0.0, min_radius_um = 0.0, max_radius_um = 0.0;
    std::vector<double> radius_bin_centres_um, radius_counts, radius_nominal_counts;
    Profile axial;   // position: height above the bottom plane along the axis
    Profile wall;    // position: distance from the cylinder wall
    double core_from_um = 0.0, core_to_um = 0.0;
    double core_packing_fraction = 0.0;   // in the core height range, whole cross-section
    double contact_gap_um = 0.0;
    std::vector<Contact> contacts;        // bead-bead, id_a < id_b, sorted
    std::vector<int> coordination;        // per bead (order of the input), bead-bead contacts
    std::vector<int> wall_contacts;       // per bead: cylinder, bottom
    std::vector<int> core_coordination_histogram;  // index = coordination, beads in the core
    double core_mean_coordination = 0.0;
    int core_beads = 0;
};

// Throws InvalidInput for an empty list or a non-positive bin.
Microstructure analyse_microstructure(const BeadList& beads, const Container& container,
                                      const MicrostructureOptions& options = {});

// Volume of the sphere (centre height c, radius r along an axis) between
// heights z0 < z1: pi * integral of (r^2 - (z - c)^2).
double sphere_slab_volume(double c, double r, double z0, double z1);
// Area of a disk of radius a whose centre is at distance d from the origin
// inside the disk of radius rho about the origin.
double disk_in_disk_area(double d, double a, double rho);

}  // namespace tomodem
