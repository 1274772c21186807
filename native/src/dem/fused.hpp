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

namespace tomodem::dem::fused {

// a * b + c, rounded once.
inline double fma(double a, double b, double c) {
    return std::fma(a, b, c);
}
// a . b as fma(a.x, b.x, fma(a.y, b.y, a.z b.z)).
inline double dot(const V3& a, const V3& b) {
    return fma(a[0], b[0], fma(a[1], b[1], a[2] * b[2]));
}
// a x b, each component one product fused into the other.
inline V3 cross(const V3& a, const V3& b) {
    return {fma(a[1], b[2], -(a[2] * b[1])), fma(a[2], b[0], -(a[0] * b[2])), fma(a[0], b[1], -(a[1] * b[0]))};
}
// s a + b.
inline V3 madd(double s, const V3& a, const V3& b) {
    return {fma(s, a[0], b[0]), fma(s, a[1], b[1]), fma(s, a[2], b[2])};
}
// b - s a.
inline V3 nmadd(double s, const V3& a, const V3& b) {
    return {fma(-s, a[0], b[0]), fma(-s, a[1], b[1]), fma(-s, a[2], b[2])};
}
// -(s a) - b.
inline V3 nmsub(double s, const V3& a, const V3& b) {
    return {fma(-s, a[0], -b[0]), fma(-s, a[1], -b[1]), fma(-s, a[2], -b[2])};
}

}  // namespace tomodem::dem::fused
