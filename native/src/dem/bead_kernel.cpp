// Four free beads per iteration in AVX2 lanes (see bead_kernel.hpp). Each
// expression transcribes one of the engine's integrate() (engine.cpp), same
// association, same IEEE operations, so every lane rounds as the scalar code.
#include "dem/bead_kernel.hpp"

#include <algorithm>

#include "dem/avx2_lanes.hpp"

namespace tomodem::dem {

#ifdef TOMODEM_HAVE_AVX2_KERNEL

using namespace avx2;

TOMODEM_AVX2_TARGET int integrate_beads4(const BeadKernelState& s, const int* free_beads, int n, BeadState* state,
                                         const BeadSum* acc, double* disp2, StepExtremes& ext) {
    const int n4 = n - n % 4;
    const R dt = bc(s.dt);
    const R3 g = bc3(s.g), gdt = bc3(s.gdt), gdt2 = bc3(s.gdt2), hc = bc3(s.hole_centre), nb = bc3(s.bottom_normal);
    R max_a2 = bc(ext.a2), max_v2 = bc(ext.v2), max_d2 = bc(ext.d2), min_h = bc(ext.min_h);
    for (int f = 0; f < n4; f += 4) {
        BeadState* const b[4] = {&state[free_beads[f]], &state[free_beads[f + 1]], &state[free_beads[f + 2]],
                                 &state[free_beads[f + 3]]};
        const BeadSum* const a[4] = {&acc[free_beads[f]], &acc[free_beads[f + 1]], &acc[free_beads[f + 2]],
                                     &acc[free_beads[f + 3]]};
        R r, inv_m_dt, fixed, im, inv_I, scratch;
        R3 x = load_field(b, &BeadState::x, r);
        R3 v = load_field(b, &BeadState::v, inv_m_dt);
        R3 w = load_field(b, &BeadState::w, fixed);
        load_field(b, &BeadState::jtot, im);
        const R3 x0 = load_field(b, &BeadState::x0, inv_I);
        const R3 J = load_field(a, &BeadSum::J, scratch);
        const R3 P = load_field(a, &BeadSum::P, scratch);
        const R3 T = load_field(a, &BeadSum::T, scratch);

        const R3 accel = g + inv_m_dt * J;
        max_a2 = max_std(max_a2, dot(accel, accel));
        x = x + dt * v + gdt2 + im * P;
        v = v + gdt + im * J;
        w = w + inv_I * T;
        max_v2 = max_std(max_v2, dot(v, v));
        const R3 moved = x - x0;
        const R d2 = dot(moved, moved);
        max_d2 = max_std(max_d2, d2);
        min_h = min_std(min_h, dot(x - hc, nb));
        store_field(b, &BeadState::x, x, r);
        store_field(b, &BeadState::v, v, inv_m_dt);
        store_field(b, &BeadState::w, w, fixed);
        store_field(b, &BeadState::jtot, J, im);
        double d2l[4];
        _mm256_storeu_pd(d2l, d2.v);
        for (int l = 0; l < 4; ++l) disp2[free_beads[f + l]] = d2l[l];
    }
    // Lane by lane into the running values: the same folds as the scalar
    // code's (exact, and NaN-ignoring in the same way).
    double l4[4][4];
    _mm256_storeu_pd(l4[0], max_a2.v), _mm256_storeu_pd(l4[1], max_v2.v);
    _mm256_storeu_pd(l4[2], max_d2.v), _mm256_storeu_pd(l4[3], min_h.v);
    for (int l = 0; l < 4; ++l) {
        ext.a2 = std::max(ext.a2, l4[0][l]), ext.v2 = std::max(ext.v2, l4[1][l]);
        ext.d2 = std::max(ext.d2, l4[2][l]), ext.min_h = std::min(ext.min_h, l4[3][l]);
    }
    return n4;
}

#else

int integrate_beads4(const BeadKernelState&, const int*, int, BeadState*, const BeadSum*, double*, StepExtremes&) {
    return 0;
}

#endif

}  // namespace tomodem::dem
