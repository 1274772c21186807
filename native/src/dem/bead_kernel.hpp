// The integration of four free beads at once (AVX2), the step's last stage:
// each bead moves by its summed contact impulses as in the engine's scalar
// integration, operation for operation (same bits), and the step's maxima
// are raised as there. Beads left over (fewer than four) are the caller's.
#pragma once

#include "dem/contact_slots.hpp"

namespace tomodem::dem {

struct BeadKernelState {
    V3 g, gdt, gdt2;  // gravity (m/s^2), g dt, g dt^2 / 2
    double dt;
    V3 hole_centre, bottom_normal;  // for the height above the bottom plane
};

// The step's running maxima (squared acceleration, speed and displacement
// since the last rebuild) and the lowest height, as std::max / std::min fold them.
struct StepExtremes {
    double a2, v2, d2, min_h;
};

// Integrates beads free_beads[0 .. n4-1], n4 the largest multiple of 4 not
// above n: state moved by acc, disp2[i] set to the squared displacement
// since the rebuild, ext raised. Returns n4 (0 without AVX2; the engine calls
// it only where pair_kernel_available()).
int integrate_beads4(const BeadKernelState& s, const int* free_beads, int n, BeadState* state, const BeadSum* acc,
                     double* disp2, StepExtremes& ext);

}  // namespace tomodem::dem
