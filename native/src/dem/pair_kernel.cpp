// Four bead-bead contacts per call in AVX2 lanes (see pair_kernel.hpp). Every
// expression below transcribes one of Engine::pair_impulse / tangential_force
// (engine.cpp) with the same association and the same IEEE operations, so
// each lane rounds exactly as the scalar code does; branches become lane
// selects. Only the kernel and its helpers carry target("avx2,fma") (internal
// linkage): inline functions of shared headers stay compiled for the base
// ISA. Fused multiply-adds stand exactly where the scalar code has
// dem/fused.hpp's forms; the compiler fuses nothing (-ffp-contract=off).
#include "dem/pair_kernel.hpp"

#include <algorithm>

#include "dem/avx2_lanes.hpp"

namespace tomodem::dem {

#ifdef TOMODEM_HAVE_AVX2_KERNEL

using namespace avx2;

bool pair_kernel_available() {
    return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
}

TOMODEM_AVX2_TARGET unsigned pair_impulses4(const PairKernelState& s, PairSlot* const* pp, Impulse* const* out,
                                            BeadSum* acc, bool store, double& max_ov) {
    PairSlot* const p[4] = {pp[0], pp[1], pp[2], pp[3]};
    const BeadState* const bi[4] = {&s.bead[p[0]->i], &s.bead[p[1]->i], &s.bead[p[2]->i], &s.bead[p[3]->i]};
    const BeadState* const bj[4] = {&s.bead[p[0]->j], &s.bead[p[1]->j], &s.bead[p[2]->j], &s.bead[p[3]->j]};
    const double dt = s.dt;
    const R zero = bc(0.0);
    const R3 zero3{zero, zero, zero};
    R ri, rj, rsum;
    const R3 xi_ = load_field(bi, &BeadState::x, ri);
    const R3 d = xi_ - load_field(bj, &BeadState::x, rj);
    const R3 xi0 = load_field(p, &PairSlot::xi, rsum);
    const R d2 = fused::dot(d, d);
    const R reach = rsum + bc(s.reach);
    const Mask far = d2 > reach * reach;
    const R dist = sqrt(d2), inv_dist = bc(1.0) / dist;
    const R3 n = inv_dist * d;
    const R ov = rsum - dist;
    R inv_m_dt_i, inv_m_dt_j;
    const R3 vi = load_field(bi, &BeadState::v, inv_m_dt_i);
    const R3 vrel = vi - load_field(bj, &BeadState::v, inv_m_dt_j);
    const R vn = inv_dist * fused::dot(vrel, d);
    const R vv = fused::dot(vrel, vrel);
    const Mask apart = (ov < zero) & (fused::fma(bc(0.5 * dt * dt), fused::fma(vv, inv_dist, bc(2.0 * s.acc_bound)),
                                                 fused::fnma(vn, bc(dt), ov)) < zero);
    const Mask none = far | apart;
    if (bits(none) == 0xFu) {  // no lane touches: nothing more to compute
        for (int l = 0; l < 4; ++l) {
            p[l]->xi = {0, 0, 0}, p[l]->j_prev = {0, 0, 0};
            if (store || !acc) out[l]->overlap_rel = -1.0;
        }
        return 0;
    }

    R meff, fixed_i, fixed_j, pad;
    const R3 jprev = load_field(p, &PairSlot::j_prev, meff);
    const R3 wi = load_field(bi, &BeadState::w, fixed_i);
    const R3 wj = load_field(bj, &BeadState::w, fixed_j);
    const R3 jtot_i = load_field(bi, &BeadState::jtot, pad);
    const R3 jtot_j = load_field(bj, &BeadState::jtot, pad);
    const R3 g = bc3(s.g);
    const Mask fi = fixed_i > zero, fj = fixed_j > zero;
    const R3 ai = select(fi, zero3, fused::madd(inv_m_dt_i, jtot_i - jprev, g));
    const R3 aj = select(fj, zero3, fused::madd(inv_m_dt_j, jtot_j + jprev, g));
    const R3 arel = ai - aj;
    const R vt2 = max_std(zero, fused::fnma(vn, vn, vv));
    const R b = fused::fnma(vt2, inv_dist, neg(inv_dist * fused::dot(arel, d)));

    // NormalPropagator::step, the pair overlapping over the whole step.
    const R v0 = neg(vn);
    const R eq = b * bc(s.inv_w0sq), y0 = ov - eq;
    const R d1 = fused::fma(bc(s.phi[1]), v0, fused::fma(bc(s.phi[0]), y0, eq));
    const Mask common = (ov >= zero) & (d1 >= zero);
    const R v1 = fused::fma(bc(s.phi[3]), v0, bc(s.phi[2]) * y0);
    const R j_per_m = fused::fma(b, bc(dt), v0) - v1;
    const R p_per_m = fused::fma(bc(0.5) * b * bc(dt), bc(dt), fused::fma(v0, bc(dt), ov)) - d1;

    const R Jn = meff * j_per_m, Pn = meff * p_per_m;
    const R3 dm = fused::madd(bc(0.5 * dt), vrel, d);
    const R3 nm = (bc(1.0) / sqrt(fused::dot(dm, dm))) * dm;
    R3 ft = zero3, xi = xi0;  // without friction the spring stays as it is
    if (s.mu > 0.0) {
        const R3 u = vrel - fused::cross(fused::madd(ri, wi, rj * wj), n);
        ft = tangential_force({dt, s.inv_dt, s.mu, s.kt_per_m, s.gt_per_m}, xi, {n, d, d2, inv_dist, vn}, u, meff, Jn);
    }
    const R3 nxf = fused::cross(n, ft);
    const R3 Jv = fused::madd(bc(dt), ft, Jn * nm);
    const R3 Pv = fused::madd(bc(0.5 * dt * dt), ft, Pn * nm);
    const R3 Ti = (neg(ri) * bc(dt)) * nxf;
    const R3 Tj = (neg(rj) * bc(dt)) * nxf;
    const R ovr = ov * lanes(p[0]->inv_rmin, p[1]->inv_rmin, p[2]->inv_rmin, p[3]->inv_rmin);

    // Lanes that touch over the whole step take the new history; lanes that
    // do not touch are cleared; the others (handed to the scalar code) keep theirs.
    const unsigned none_bits = bits(none), common_bits = bits(common) & ~none_bits;
    const Mask take = {_mm256_andnot_pd(none.m, common.m)};
    store_field(p, &PairSlot::xi, select(take, xi, select(none, zero3, xi0)), rsum);
    store_field(p, &PairSlot::j_prev, select(take, Jv, select(none, zero3, jprev)), meff);
    const unsigned scalar_bits = ~(none_bits | common_bits) & 0xFu;
    __m256d J4[4] = {Jv.x.v, Jv.y.v, Jv.z.v, select(take, ovr, bc(-1.0)).v};
    __m256d P4[4] = {Pv.x.v, Pv.y.v, Pv.z.v, zero.v};
    __m256d Ti4[4] = {Ti.x.v, Ti.y.v, Ti.z.v, zero.v};
    __m256d Tj4[4] = {Tj.x.v, Tj.y.v, Tj.z.v, zero.v};
    transpose(J4[0], J4[1], J4[2], J4[3]);
    transpose(P4[0], P4[1], P4[2], P4[3]);
    transpose(Ti4[0], Ti4[1], Ti4[2], Ti4[3]);
    transpose(Tj4[0], Tj4[1], Tj4[2], Tj4[3]);
    if (acc && !scalar_bits) {
        // engine.cpp's add_pair, lane by lane in order (lanes may share a bead).
        for (int l = 0; l < 4; ++l) {
            if (!(common_bits & (1u << l))) continue;
            BeadSum &a = acc[p[l]->i], &b = acc[p[l]->j];
            _mm256_store_pd(a.J.data(), _mm256_add_pd(_mm256_load_pd(a.J.data()), J4[l]));
            _mm256_store_pd(a.P.data(), _mm256_add_pd(_mm256_load_pd(a.P.data()), P4[l]));
            _mm256_store_pd(a.T.data(), _mm256_add_pd(_mm256_load_pd(a.T.data()), Ti4[l]));
            _mm256_store_pd(b.J.data(), _mm256_sub_pd(_mm256_load_pd(b.J.data()), J4[l]));
            _mm256_store_pd(b.P.data(), _mm256_sub_pd(_mm256_load_pd(b.P.data()), P4[l]));
            _mm256_store_pd(b.T.data(), _mm256_add_pd(_mm256_load_pd(b.T.data()), Tj4[l]));
        }
    }
    if (store || scalar_bits || !acc) {
        for (int l = 0; l < 4; ++l) {
            Impulse& o = *out[l];
            _mm256_store_pd(o.J.data(), J4[l]), _mm256_store_pd(o.P.data(), P4[l]);
            _mm256_store_pd(o.Ti.data(), Ti4[l]), _mm256_store_pd(o.Tj.data(), Tj4[l]);
        }
    }
    if (!scalar_bits) {
        double ovl[4];
        _mm256_storeu_pd(ovl, ovr.v);
        for (int l = 0; l < 4; ++l) {
            if (common_bits & (1u << l)) max_ov = std::max(max_ov, ovl[l]);
        }
    }
    return common_bits | (scalar_bits << 4);
}

#else

bool pair_kernel_available() {
    return false;
}
unsigned pair_impulses4(const PairKernelState&, PairSlot* const*, Impulse* const*, BeadSum*, bool, double&) {
    return kScalarLanes;
}

#endif

}  // namespace tomodem::dem
