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
    const BeadState* bead;
    V3 g;
    double dt, inv_dt, reach, acc_bound;
    // The normal propagator over dt (dem/contact_law.hpp): [y, v] -> [y, v].
    double phi[4], inv_w0sq;
    double mu, kt_per_m, gt_per_m;
};

// True when this CPU runs the AVX2 kernels (pairs here; walls and beads too:
// dem/wall_kernel.hpp, dem/bead_kernel.hpp).
bool pair_kernel_available();

// Pairs *p[0..3]. Returns, per lane l, bit l of the result:
//   touching (bit l of the low nibble)   the contact acts this step (the
//                                        history updated as the scalar code does);
//   scalar   (bit l of the high nibble)  this lane was left untouched: run the
//                                        scalar code for it.
// A lane with neither bit set does not touch this step; its history is cleared.
// With no scalar lane, the kernel finishes the four lanes in order: with
// acc, it adds each touching lane's impulses to its two beads' sums there
// (as the engine's add_pair); with store (or without acc), it stores them in
// *out[l], overlap_rel -1 for a lane that does not touch; and it raises
// max_ov to the touching lanes' overlap_rel. With a scalar lane it stores
// every lane's impulses in *out[l] (overlap_rel -1 where not touching) and
// leaves acc and max_ov to the caller.
inline constexpr unsigned kScalarLanes = 0xF0u;
unsigned pair_impulses4(const PairKernelState& s, PairSlot* const* p, Impulse* const* out, BeadSum* acc, bool store,
                        double& max_ov);

}  // namespace tomodem::dem
