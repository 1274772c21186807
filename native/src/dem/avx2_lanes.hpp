// AVX2 lanes for the DEM kernels (pair_kernel.cpp, bead_kernel.cpp): four
// doubles per value, the IEEE operations of the scalar code one for one
// (fused multiply-adds only where the scalar code fuses them too, through
// dem/fused.hpp's forms, mirrored here in `fused`), masks for branches, and
// the 4 x 4 transposes that move the 32-byte quads of dem/contact_slots.hpp.
// Everything carries target("avx2,fma") and internal linkage, so only the
// kernels' own translation units contain AVX2 code, chosen at run time.
#pragma once

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>
#define TOMODEM_HAVE_AVX2_KERNEL 1
#endif

#ifdef TOMODEM_HAVE_AVX2_KERNEL

#include "dem/contact_slots.hpp"

#define TOMODEM_AVX2_TARGET __attribute__((target("avx2,fma")))
#define TOMODEM_AVX2 TOMODEM_AVX2_TARGET __attribute__((always_inline)) inline

namespace tomodem::dem::avx2 {
namespace {  // internal linkage: each kernel's translation unit its own copy


struct R {
    __m256d v;
};
struct Mask {
    __m256d m;
};
struct R3 {
    R x, y, z;
};

TOMODEM_AVX2 R bc(double a) { return {_mm256_set1_pd(a)}; }
TOMODEM_AVX2 R operator+(R a, R b) { return {_mm256_add_pd(a.v, b.v)}; }
TOMODEM_AVX2 R operator-(R a, R b) { return {_mm256_sub_pd(a.v, b.v)}; }
TOMODEM_AVX2 R operator*(R a, R b) { return {_mm256_mul_pd(a.v, b.v)}; }
TOMODEM_AVX2 R operator/(R a, R b) { return {_mm256_div_pd(a.v, b.v)}; }
TOMODEM_AVX2 R neg(R a) { return {_mm256_xor_pd(a.v, _mm256_set1_pd(-0.0))}; }  // exact, as unary minus
TOMODEM_AVX2 R sqrt(R a) { return {_mm256_sqrt_pd(a.v)}; }
// Ordered comparisons: false with a NaN, as the scalar operators.
TOMODEM_AVX2 Mask operator>(R a, R b) { return {_mm256_cmp_pd(a.v, b.v, _CMP_GT_OQ)}; }
TOMODEM_AVX2 Mask operator<(R a, R b) { return {_mm256_cmp_pd(a.v, b.v, _CMP_LT_OQ)}; }
TOMODEM_AVX2 Mask operator>=(R a, R b) { return {_mm256_cmp_pd(a.v, b.v, _CMP_GE_OQ)}; }
TOMODEM_AVX2 Mask operator&(Mask a, Mask b) { return {_mm256_and_pd(a.m, b.m)}; }
TOMODEM_AVX2 Mask operator|(Mask a, Mask b) { return {_mm256_or_pd(a.m, b.m)}; }
TOMODEM_AVX2 R select(Mask m, R yes, R no) { return {_mm256_blendv_pd(no.v, yes.v, m.m)}; }
TOMODEM_AVX2 R3 select(Mask m, const R3& yes, const R3& no) {
    return {select(m, yes.x, no.x), select(m, yes.y, no.y), select(m, yes.z, no.z)};
}
TOMODEM_AVX2 unsigned bits(Mask m) { return static_cast<unsigned>(_mm256_movemask_pd(m.m)); }

TOMODEM_AVX2 R3 operator+(const R3& a, const R3& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
TOMODEM_AVX2 R3 operator-(const R3& a, const R3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
TOMODEM_AVX2 R3 operator*(R s, const R3& a) { return {s * a.x, s * a.y, s * a.z}; }
TOMODEM_AVX2 R dot(const R3& a, const R3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
TOMODEM_AVX2 R3 cross(const R3& a, const R3& b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
TOMODEM_AVX2 R norm(const R3& a) { return sqrt(dot(a, a)); }
// std::max(a, b) is (a < b) ? b : a; kept exactly (signed zeros included).
TOMODEM_AVX2 R max_std(R a, R b) { return select(a < b, b, a); }
// std::min(a, b) is (b < a) ? b : a.
TOMODEM_AVX2 R min_std(R a, R b) { return select(b < a, b, a); }

// dem/fused.hpp's forms in lanes: the same products fused, in the same order.
namespace fused {
TOMODEM_AVX2 R fma(R a, R b, R c) { return {_mm256_fmadd_pd(a.v, b.v, c.v)}; }
TOMODEM_AVX2 R dot(const R3& a, const R3& b) { return fma(a.x, b.x, fma(a.y, b.y, a.z * b.z)); }
// a b - c rounded once: fma(a, b, -c), the negation exact.
TOMODEM_AVX2 R fms(R a, R b, R c) { return {_mm256_fmsub_pd(a.v, b.v, c.v)}; }
TOMODEM_AVX2 R3 cross(const R3& a, const R3& b) {
    return {fms(a.y, b.z, a.z * b.y), fms(a.z, b.x, a.x * b.z), fms(a.x, b.y, a.y * b.x)};
}
TOMODEM_AVX2 R3 madd(R s, const R3& a, const R3& b) { return {fma(s, a.x, b.x), fma(s, a.y, b.y), fma(s, a.z, b.z)}; }
// c - a b rounded once, as fma(-a, b, c).
TOMODEM_AVX2 R fnma(R a, R b, R c) { return {_mm256_fnmadd_pd(a.v, b.v, c.v)}; }
TOMODEM_AVX2 R3 nmadd(R s, const R3& a, const R3& b) {
    return {fnma(s, a.x, b.x), fnma(s, a.y, b.y), fnma(s, a.z, b.z)};
}
// -(a b) - c rounded once, as fma(-a, b, -c).
TOMODEM_AVX2 R fnms(R a, R b, R c) { return {_mm256_fnmsub_pd(a.v, b.v, c.v)}; }
TOMODEM_AVX2 R3 nmsub(R s, const R3& a, const R3& b) {
    return {fnms(s, a.x, b.x), fnms(s, a.y, b.y), fnms(s, a.z, b.z)};
}
}  // namespace fused

TOMODEM_AVX2 R lanes(double a0, double a1, double a2, double a3) { return {_mm256_setr_pd(a0, a1, a2, a3)}; }
TOMODEM_AVX2 R3 bc3(const V3& a) { return {bc(a[0]), bc(a[1]), bc(a[2])}; }

// 4 x 4 transpose: quad l of the input holds lane l's (x, y, z, w); the
// output holds x, y, z, w of the four lanes. Its own inverse.
TOMODEM_AVX2 void transpose(__m256d& a, __m256d& b, __m256d& c, __m256d& d) {
    const __m256d t0 = _mm256_unpacklo_pd(a, b), t1 = _mm256_unpackhi_pd(a, b);
    const __m256d t2 = _mm256_unpacklo_pd(c, d), t3 = _mm256_unpackhi_pd(c, d);
    a = _mm256_permute2f128_pd(t0, t2, 0x20), b = _mm256_permute2f128_pd(t1, t3, 0x20);
    c = _mm256_permute2f128_pd(t0, t2, 0x31), d = _mm256_permute2f128_pd(t1, t3, 0x31);
}
// The quads at q[0..3] (32-byte aligned), one per lane: the vector and the fourth field.
TOMODEM_AVX2 R3 load_quads(const double* const (&q)[4], R& fourth) {
    __m256d a = _mm256_load_pd(q[0]), b = _mm256_load_pd(q[1]), c = _mm256_load_pd(q[2]), d = _mm256_load_pd(q[3]);
    transpose(a, b, c, d);
    fourth = {d};
    return {{a}, {b}, {c}};
}
TOMODEM_AVX2 void store_quads(double* const (&q)[4], const R3& v, R fourth) {
    __m256d a = v.x.v, b = v.y.v, c = v.z.v, d = fourth.v;
    transpose(a, b, c, d);
    _mm256_store_pd(q[0], a), _mm256_store_pd(q[1], b), _mm256_store_pd(q[2], c), _mm256_store_pd(q[3], d);
}
// Quad field `member` (a V3 and the double after it) of the records
// rec[0..3]: the vector and the fourth field, lane by lane.
template <class T, class M>
TOMODEM_AVX2 R3 load_field(T* const (&rec)[4], M member, R& fourth) {
    const double* const q[4] = {(rec[0]->*member).data(), (rec[1]->*member).data(), (rec[2]->*member).data(),
                                (rec[3]->*member).data()};
    return load_quads(q, fourth);
}
template <class T, class M>
TOMODEM_AVX2 void store_field(T* const (&rec)[4], M member, const R3& v, R fourth) {
    double* const q[4] = {(rec[0]->*member).data(), (rec[1]->*member).data(), (rec[2]->*member).data(),
                          (rec[3]->*member).data()};
    store_quads(q, v, fourth);
}

// engine.cpp's tangential_force() with tau = dt, lane by lane (Cundall-Strack:
// the spring rotated into the tangent plane keeping its length, extended by
// the slip, capped at mu times the mean normal force): returns the force and
// updates the spring xi. meff: the contact's effective mass; Jn its normal impulse.
struct TangentialLaw {
    double dt, inv_dt, mu, kt_per_m, gt_per_m;
};
// engine.cpp's TangentFrame in lanes.
struct TangentFrame {
    R3 n, d;
    R d2, inv_dist, un;
};
TOMODEM_AVX2 R3 tangential_force(const TangentialLaw& law, R3& xi, const TangentFrame& f, const R3& u, R meff, R Jn) {
    const R zero = bc(0.0);
    const R3 ut = fused::nmadd(f.un, f.n, u);
    const R old2 = fused::dot(xi, xi);
    const Mask had = old2 > zero;
    const R xd = fused::dot(xi, f.d), q = old2 * f.d2;
    const R den = fused::fnma(xd, xd, q);
    const R3 xr = fused::nmadd(xd * f.inv_dist, f.n, xi);
    const Mask keep_length = had & (den > zero);
    xi = select(keep_length, sqrt(q / den) * xr, select(had, xr, xi));
    xi = fused::madd(bc(law.dt), ut, xi);
    const R mt = bc(2.0 / 7.0) * meff;
    const R kt = bc(law.kt_per_m) * mt, gt = bc(law.gt_per_m) * mt;
    R3 ft = fused::nmsub(kt, xi, gt * ut);
    const R fn = Jn * bc(law.inv_dt);
    const R cap = bc(law.mu) * select(fn < zero, zero, fn);  // std::max(fn, 0.0)
    const R f2 = fused::dot(ft, ft);
    const Mask slide = f2 > cap * cap;
    if (bits(slide)) {  // the square root and divisions only where a lane slides
        const R3 ft_cap = (cap / sqrt(f2)) * ft;
        xi = select(slide, (bc(-1.0) / kt) * fused::madd(gt, ut, ft_cap), xi);
        ft = select(slide, ft_cap, ft);
    }
    return ft;
}

}  // namespace
}  // namespace tomodem::dem::avx2

#endif
