// Fused multiply-adds of the contact code (docs/dem.md, "Performance",
// tenth round), written out where they are meant: the scalar contact code and
// its AVX2 lanes (avx2_lanes.hpp, the same forms with the same names) fuse
// the same products, so each lane still rounds exactly as the scalar code.
// The DEM is built with -ffp-contract=off, so no compiler fuses anything else
// on either path. std::fma is exact on every machine (the AVX2 kernels run
// only where the CPU has FMA; elsewhere libm computes it in software, slower,
// to the same bits).
#pragma once

#include <cmath>

#include "dem/walls.hpp"

// Functions that run the scalar contact code, built twice on x86-64 (GCC):
// for CPUs with FMA, where std::fma is one instruction, and for the rest,
// where it is a call into libm; picked when the library loads. The bits are
// the same (std::fma is exact either way).
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define TOMODEM_FMA_CLONES __attribute__((target_clones("fma", "default")))
#else
#define TOMODEM_FMA_CLONES
#endif

namespace tomodem::dem::fused {

// a * b + c, rounded once.
[[gnu::always_inline]] inline double fma(double a, double b, double c) {
    return std::fma(a, b, c);
}
// a . b as fma(a.x, b.x, fma(a.y, b.y, a.z b.z)).
[[gnu::always_inline]] inline double dot(const V3& a, const V3& b) {
    return fma(a[0], b[0], fma(a[1], b[1], a[2] * b[2]));
}
// a x b, each component one product fused into the other.
[[gnu::always_inline]] inline V3 cross(const V3& a, const V3& b) {
    return {fma(a[1], b[2], -(a[2] * b[1])), fma(a[2], b[0], -(a[0] * b[2])), fma(a[0], b[1], -(a[1] * b[0]))};
}
// s a + b.
[[gnu::always_inline]] inline V3 madd(double s, const V3& a, const V3& b) {
    return {fma(s, a[0], b[0]), fma(s, a[1], b[1]), fma(s, a[2], b[2])};
}
// b - s a.
[[gnu::always_inline]] inline V3 nmadd(double s, const V3& a, const V3& b) {
    return {fma(-s, a[0], b[0]), fma(-s, a[1], b[1]), fma(-s, a[2], b[2])};
}
// -(s a) - b.
[[gnu::always_inline]] inline V3 nmsub(double s, const V3& a, const V3& b) {
    return {fma(-s, a[0], -b[0]), fma(-s, a[1], -b[1]), fma(-s, a[2], -b[2])};
}

}  // namespace tomodem::dem::fused
