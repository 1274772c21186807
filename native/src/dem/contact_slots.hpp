// The per-contact and per-bead records of the DEM time loop (docs/dem.md,
// "Performance"), shared by the engine and its vectorised pair kernel.
// Vectors are stored as 32-byte quads (three components and one more field),
// aligned, so the kernel moves four records' vectors with four loads and a
// 4 x 4 transpose instead of twelve scalar loads and inserts.
#pragma once

#include <cstddef>

#include "dem/walls.hpp"

namespace tomodem::dem {

struct alignas(32) PairSlot {
    V3 xi{0, 0, 0};  // tangential spring (m), history of the contact
    // Constant while the list lives (fixed flags change only with a rebuild).
    double rsum = 0.0;    // r_i + r_j (m)
    V3 j_prev{0, 0, 0};   // its impulse on i over the previous step (N s)
    double meff = 0.0;    // 1 / (1/m_i + 1/m_j), an immobilised bead counting as infinite
    int i = 0, j = 0;
    double inv_rmin = 0.0;  // 1 / min(r_i, r_j) (1/m)
};
struct alignas(32) WallSlot {
    V3 xi{0, 0, 0};      // tangential spring (m)
    double pad_xi = 0.0;
    V3 j_prev{0, 0, 0};  // impulse on the bead over the previous step (N s)
    double pad_j = 0.0;
    int i = 0, wall = 0;  // bead, and which wall (dem::Wall)
};
// On bead i: velocity impulse (N s), position impulse (N s^2); torque
// impulses on i and j (N m s). The fourth field of each quad is padding, kept
// zero, except J's, which carries the contact's overlap / min radius.
struct alignas(32) Impulse {
    V3 J{0, 0, 0};
    double overlap_rel = 0.0;
    V3 P{0, 0, 0};
    double pad_p = 0.0;
    V3 Ti{0, 0, 0};
    double pad_ti = 0.0;
    V3 Tj{0, 0, 0};
    double pad_tj = 0.0;
};
// A bead's state as the engine keeps it, with the constants its kernels
// read beside it: position and radius (m), velocity (m/s) and 1 / (m dt),
// spin (rad/s) and the immobilised flag (1 or 0, set at each list rebuild),
// the last step's total contact impulse (N s) and 1 / m, the position at
// the last list rebuild and 1 / I. Aligned to a cache line, so that what
// another bead's contact reads (x through inv_m) is exactly two lines: the
// thread team prefetches those two for the beads that cross between cores.
struct alignas(64) BeadState {
    V3 x{0, 0, 0};
    double r = 0.0;
    V3 v{0, 0, 0};
    double inv_m_dt = 0.0;
    V3 w{0, 0, 0};
    double fixed = 0.0;
    V3 jtot{0, 0, 0};
    double inv_m = 0.0;
    V3 x0{0, 0, 0};
    double inv_I = 0.0;
};
static_assert(alignof(BeadState) == 64 && offsetof(BeadState, x0) == 128, "a contact's reads: two whole lines");

// A bead's summed contact impulses over the step (the one-thread path adds
// each contact into its two beads as it is computed). Fourth fields: scratch.
struct alignas(32) BeadSum {
    V3 J{0, 0, 0};
    double scratch_j = 0.0;
    V3 P{0, 0, 0};
    double scratch_p = 0.0;
    V3 T{0, 0, 0};
    double scratch_t = 0.0;
};

}  // namespace tomodem::dem
