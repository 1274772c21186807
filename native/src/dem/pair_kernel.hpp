// Four bead-bead contacts at once (AVX2), for the common case: the pair
// overlaps over the whole step, or is apart and cannot touch within it.
// The kernel performs, lane by lane, exactly the IEEE operations of the
// engine's scalar Engine::pair_impulse in the same order (no fused
// multiply-add), so both give the same bits; a lane whose pair enters or
// leaves contact within the step is handed back to the scalar code.
#pragma once

#include <cstdint>

#include "dem/contact_slots.hpp"

namespace tomodem::dem {

// What the kernel reads of the engine: bead state and the step's constants.
struct PairKernelState {
    const V3 *x, *v, *w, *jtot;
    const double *r, *inv_m_dt;
    const char* fixed;
    V3 g;
    double dt, inv_dt, reach, acc_bound;
    // The normal propagator over dt (dem/contact_law.hpp): [y, v] -> [y, v].
    double phi[4], inv_w0sq;
    double mu, kt_per_m, gt_per_m;
};

// True when this CPU runs the AVX2 kernel.
bool pair_kernel_available();

// Pairs *p[0..3]: fills out[l] and returns, per lane l, bit l of the result:
//   touching (bit l of the low nibble)   the contact acts this step (out[l] valid,
//                                        the history updated as the scalar code does);
//   scalar   (bit l of the high nibble)  this lane was left untouched: run the
//                                        scalar code for it.
// A lane with neither bit set does not touch this step; its history is cleared.
unsigned pair_impulses4(const PairKernelState& s, PairSlot* const* p, Impulse* out);

}  // namespace tomodem::dem
