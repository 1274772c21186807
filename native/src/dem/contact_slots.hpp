// The per-contact records of the DEM time loop (docs/dem.md, "Performance"),
// shared by the engine and its vectorised pair kernel.
#pragma once

#include "dem/walls.hpp"

namespace tomodem::dem {

struct PairSlot {
    int i, j;
    V3 xi;      // tangential spring (m), history of the contact
    V3 j_prev;  // its impulse on i over the previous step (N s)
    // Constant while the list lives (fixed flags change only with a rebuild).
    double rsum = 0.0;      // r_i + r_j (m)
    double inv_rmin = 0.0;  // 1 / min(r_i, r_j) (1/m)
    double meff = 0.0;      // 1 / (1/m_i + 1/m_j), an immobilised bead counting as infinite
};
struct WallSlot {
    int i, wall;
    V3 xi;
    V3 j_prev;
};
struct Impulse {
    V3 J, P, Ti, Tj;  // on bead i: velocity impulse (N s), position impulse (N s^2); torque impulses (N m s)
    double overlap_rel;
};

}  // namespace tomodem::dem
