// Four bead-bead contacts per call in AVX2 lanes (see pair_kernel.hpp). Every
// expression below transcribes one of Engine::pair_impulse / tangential_force
// (engine.cpp) with the same association and the same IEEE operations, so
// each lane rounds exactly as the scalar code does; branches become lane
// selects. Only the kernel and its helpers carry target("avx2") (internal
// linkage): inline functions of shared headers stay compiled for the base
// ISA, and no fused multiply-add is enabled (it would change the bits).
#include "dem/pair_kernel.hpp"

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>
#define TOMODEM_HAVE_AVX2_KERNEL 1
#endif

namespace tomodem::dem {

#ifdef TOMODEM_HAVE_AVX2_KERNEL

#define AVX2 __attribute__((target("avx2"), always_inline)) inline

namespace {

struct R {
    __m256d v;
};
struct Mask {
    __m256d m;
};
struct R3 {
    R x, y, z;
};

AVX2 R bc(double a) { return {_mm256_set1_pd(a)}; }
AVX2 R operator+(R a, R b) { return {_mm256_add_pd(a.v, b.v)}; }
AVX2 R operator-(R a, R b) { return {_mm256_sub_pd(a.v, b.v)}; }
AVX2 R operator*(R a, R b) { return {_mm256_mul_pd(a.v, b.v)}; }
AVX2 R operator/(R a, R b) { return {_mm256_div_pd(a.v, b.v)}; }
AVX2 R neg(R a) { return {_mm256_xor_pd(a.v, _mm256_set1_pd(-0.0))}; }  // exact, as unary minus
AVX2 R sqrt(R a) { return {_mm256_sqrt_pd(a.v)}; }
// Ordered comparisons: false with a NaN, as the scalar operators.
AVX2 Mask operator>(R a, R b) { return {_mm256_cmp_pd(a.v, b.v, _CMP_GT_OQ)}; }
AVX2 Mask operator<(R a, R b) { return {_mm256_cmp_pd(a.v, b.v, _CMP_LT_OQ)}; }
AVX2 Mask operator>=(R a, R b) { return {_mm256_cmp_pd(a.v, b.v, _CMP_GE_OQ)}; }
AVX2 Mask operator&(Mask a, Mask b) { return {_mm256_and_pd(a.m, b.m)}; }
AVX2 Mask operator|(Mask a, Mask b) { return {_mm256_or_pd(a.m, b.m)}; }
AVX2 R select(Mask m, R yes, R no) { return {_mm256_blendv_pd(no.v, yes.v, m.m)}; }
AVX2 R3 select(Mask m, const R3& yes, const R3& no) {
    return {select(m, yes.x, no.x), select(m, yes.y, no.y), select(m, yes.z, no.z)};
}
AVX2 unsigned bits(Mask m) { return static_cast<unsigned>(_mm256_movemask_pd(m.m)); }

AVX2 R3 operator+(const R3& a, const R3& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
AVX2 R3 operator-(const R3& a, const R3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
AVX2 R3 operator*(R s, const R3& a) { return {s * a.x, s * a.y, s * a.z}; }
AVX2 R dot(const R3& a, const R3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
AVX2 R3 cross(const R3& a, const R3& b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
AVX2 R norm(const R3& a) { return sqrt(dot(a, a)); }
// std::max(a, b) is (a < b) ? b : a; kept exactly (signed zeros included).
AVX2 R max_std(R a, R b) { return select(a < b, b, a); }

AVX2 R lanes(double a0, double a1, double a2, double a3) { return {_mm256_setr_pd(a0, a1, a2, a3)}; }
AVX2 R gather(const double* base, const int* idx) { return lanes(base[idx[0]], base[idx[1]], base[idx[2]], base[idx[3]]); }
AVX2 R3 gather(const V3* base, const int* idx) {
    const V3 &a = base[idx[0]], &b = base[idx[1]], &c = base[idx[2]], &d = base[idx[3]];
    return {lanes(a[0], b[0], c[0], d[0]), lanes(a[1], b[1], c[1], d[1]), lanes(a[2], b[2], c[2], d[2])};
}
AVX2 R3 bc3(const V3& a) { return {bc(a[0]), bc(a[1]), bc(a[2])}; }
AVX2 void store(const R3& a, double (&out)[3][4]) {
    _mm256_storeu_pd(out[0], a.x.v), _mm256_storeu_pd(out[1], a.y.v), _mm256_storeu_pd(out[2], a.z.v);
}

}  // namespace

bool pair_kernel_available() { return __builtin_cpu_supports("avx2"); }

__attribute__((target("avx2"))) unsigned pair_impulses4(const PairKernelState& s, PairSlot* const* pp, Impulse* out) {
    PairSlot &p0 = *pp[0], &p1 = *pp[1], &p2 = *pp[2], &p3 = *pp[3];
    PairSlot* const p[4] = {&p0, &p1, &p2, &p3};
    const int I[4] = {p0.i, p1.i, p2.i, p3.i}, J[4] = {p0.j, p1.j, p2.j, p3.j};
    const double dt = s.dt;
    const R zero = bc(0.0);
    const R3 zero3{zero, zero, zero};
    const R3 d = gather(s.x, I) - gather(s.x, J);
    const R d2 = dot(d, d);
    const R rsum = lanes(p0.rsum, p1.rsum, p2.rsum, p3.rsum);
    const R reach = rsum + bc(s.reach);
    const Mask far = d2 > reach * reach;
    const R dist = sqrt(d2), inv_dist = bc(1.0) / dist;
    const R3 n = inv_dist * d;
    const R ov = rsum - dist;
    const R3 vrel = gather(s.v, I) - gather(s.v, J);
    const R vn = dot(vrel, n);
    const R vv = dot(vrel, vrel);
    const Mask apart = (ov < zero) & (ov - vn * bc(dt) + bc(0.5 * dt * dt) * (bc(2.0 * s.acc_bound) + vv * inv_dist) < zero);
    const Mask none = far | apart;
    if (bits(none) == 0xFu) {  // no lane touches: nothing more to compute
        for (int l = 0; l < 4; ++l) p[l]->xi = {0, 0, 0}, p[l]->j_prev = {0, 0, 0};
        return 0;
    }

    const R3 jprev{lanes(p0.j_prev[0], p1.j_prev[0], p2.j_prev[0], p3.j_prev[0]),
                   lanes(p0.j_prev[1], p1.j_prev[1], p2.j_prev[1], p3.j_prev[1]),
                   lanes(p0.j_prev[2], p1.j_prev[2], p2.j_prev[2], p3.j_prev[2])};
    const R3 g = bc3(s.g);
    const Mask fi = lanes(s.fixed[I[0]], s.fixed[I[1]], s.fixed[I[2]], s.fixed[I[3]]) > zero;
    const Mask fj = lanes(s.fixed[J[0]], s.fixed[J[1]], s.fixed[J[2]], s.fixed[J[3]]) > zero;
    const R3 ai = select(fi, zero3, g + gather(s.inv_m_dt, I) * (gather(s.jtot, I) - jprev));
    const R3 aj = select(fj, zero3, g + gather(s.inv_m_dt, J) * (gather(s.jtot, J) + jprev));
    const R3 arel = ai - aj;
    const R vt2 = max_std(zero, vv - vn * vn);
    const R b = neg(dot(arel, n)) - vt2 * inv_dist;

    // NormalPropagator::step, the pair overlapping over the whole step.
    const R v0 = neg(vn);
    const R eq = b * bc(s.inv_w0sq), y0 = ov - eq;
    const R d1 = eq + bc(s.phi[0]) * y0 + bc(s.phi[1]) * v0;
    const Mask common = (ov >= zero) & (d1 >= zero);
    const R v1 = bc(s.phi[2]) * y0 + bc(s.phi[3]) * v0;
    const R j_per_m = v0 + b * bc(dt) - v1;
    const R p_per_m = ov + v0 * bc(dt) + bc(0.5) * b * bc(dt) * bc(dt) - d1;

    const R meff = lanes(p0.meff, p1.meff, p2.meff, p3.meff);
    const R Jn = meff * j_per_m, Pn = meff * p_per_m;
    const R3 dm = d + bc(0.5 * dt) * vrel;
    const R3 nm = (bc(1.0) / norm(dm)) * dm;
    const R ri = gather(s.r, I), rj = gather(s.r, J);
    R3 ft = zero3, xi = zero3;
    if (s.mu > 0.0) {
        const R3 u = vrel - cross(ri * gather(s.w, I) + rj * gather(s.w, J), n);
        // tangential_force(), tau = dt.
        const R3 ut = u - dot(u, n) * n;
        const R3 xi0{lanes(p0.xi[0], p1.xi[0], p2.xi[0], p3.xi[0]),
                     lanes(p0.xi[1], p1.xi[1], p2.xi[1], p3.xi[1]),
                     lanes(p0.xi[2], p1.xi[2], p2.xi[2], p3.xi[2])};
        const R old2 = dot(xi0, xi0);
        const Mask had = old2 > zero;
        const R3 xr = xi0 - dot(xi0, n) * n;
        const R now2 = dot(xr, xr);
        const Mask keep_length = had & (now2 > zero);
        xi = select(keep_length, sqrt(old2 / now2) * xr, select(had, xr, xi0));
        xi = xi + bc(dt) * ut;
        const R mt = bc(2.0 / 7.0) * meff;
        const R kt = bc(s.kt_per_m) * mt, gt = bc(s.gt_per_m) * mt;
        ft = neg(kt) * xi - gt * ut;
        const R fn = Jn * bc(s.inv_dt);
        const R cap = bc(s.mu) * select(fn < zero, zero, fn);  // std::max(fn, 0.0)
        const R f2 = dot(ft, ft);
        const Mask slide = f2 > cap * cap;
        const R3 ft_cap = (cap / sqrt(f2)) * ft;
        xi = select(slide, (bc(-1.0) / kt) * (ft_cap + gt * ut), xi);
        ft = select(slide, ft_cap, ft);
    }
    const R3 nxf = cross(n, ft);
    const R3 Jv = Jn * nm + bc(dt) * ft;
    const R3 Pv = Pn * nm + bc(0.5 * dt * dt) * ft;
    const R3 Ti = (neg(ri) * bc(dt)) * nxf;
    const R3 Tj = (neg(rj) * bc(dt)) * nxf;
    const R ovr = ov * lanes(p0.inv_rmin, p1.inv_rmin, p2.inv_rmin, p3.inv_rmin);

    const unsigned none_bits = bits(none), common_bits = bits(common) & ~none_bits;
    double jv[3][4], pv[3][4], ti[3][4], tj[3][4], xv[3][4], ovl[4];
    store(Jv, jv), store(Pv, pv), store(Ti, ti), store(Tj, tj), store(xi, xv);
    _mm256_storeu_pd(ovl, ovr.v);
    unsigned result = 0;
    for (int l = 0; l < 4; ++l) {
        PairSlot& q = *p[l];
        if (none_bits & (1u << l)) {
            q.xi = {0, 0, 0}, q.j_prev = {0, 0, 0};
        } else if (common_bits & (1u << l)) {
            Impulse& o = out[l];
            for (int c = 0; c < 3; ++c) o.J[c] = jv[c][l], o.P[c] = pv[c][l], o.Ti[c] = ti[c][l], o.Tj[c] = tj[c][l];
            o.overlap_rel = ovl[l];
            q.j_prev = o.J;
            if (s.mu > 0.0) q.xi = {xv[0][l], xv[1][l], xv[2][l]};
            result |= 1u << l;
        } else {
            result |= 16u << l;
        }
    }
    return result;
}

#else

bool pair_kernel_available() { return false; }
unsigned pair_impulses4(const PairKernelState&, PairSlot* const*, Impulse*) { return 0xF0u; }

#endif

}  // namespace tomodem::dem
