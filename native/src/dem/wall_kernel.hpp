// Four bead-wall contacts at once (AVX2), for the common case: a bead
// pressed over the whole step against the cylinder, the bottom plane or the
// shutter. Lane by lane the kernel performs the IEEE operations of the
// engine's Engine::wall_impulse and Walls::contact in the same order, so both
// give the same bits; a lane at the hole's edge or in its tube, or one that
// enters or leaves contact within the step, is handed back to the scalar code.
#pragma once

#include "dem/contact_slots.hpp"
#include "dem/walls.hpp"

namespace tomodem::dem {

struct WallKernelState {
    const BeadState* bead;
    const double* mass;
    const Walls* walls;
    bool shutter;  // the hole is closed
    V3 g;
    double dt, inv_dt;
    double phi[4], inv_w0sq;  // the normal propagator over dt (dem/contact_law.hpp)
    double mu, kt_per_m, gt_per_m;
};

// Wall contacts *p[0..3]; the result's bits and the use of acc, out and
// max_ov are those of pair_impulses4 (dem/pair_kernel.hpp), acc taking J, P
// and Ti of each touching lane.
unsigned wall_impulses4(const WallKernelState& s, WallSlot* const* p, Impulse* const* out, BeadSum* acc, double& max_ov);

}  // namespace tomodem::dem
