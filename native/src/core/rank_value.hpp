// The value of rank k among m numbers, what std::nth_element gives, found by
// the numbers' leading bits first: a histogram of the top Bits bits of an
// order-preserving key of each number's bits finds the one bucket holding
// rank k, and only that bucket is partially sorted. Two passes and a small
// selection instead of a partial sort of all (the refinement's robust scale
// over a few thousand residuals, the splash mask's glass quantiles over
// millions of voxels).
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <type_traits>
#include <vector>

namespace tomodem {

// a[0 .. m) is reordered; k < m.
template <int Bits, class T>
T rank_value(T* a, std::size_t m, std::size_t k) {
    static_assert(std::is_floating_point_v<T> && (sizeof(T) == 4 || sizeof(T) == 8));
    using U = std::conditional_t<sizeof(T) == 4, std::uint32_t, std::uint64_t>;
    constexpr int kWidth = 8 * sizeof(T);
    static_assert(Bits > 0 && Bits <= 16);
    auto bucket = [](T x) {
        U b;
        std::memcpy(&b, &x, sizeof b);
        const U sign = U{1} << (kWidth - 1);
        const U key = (b & sign) ? ~b : b | sign;  // increasing with x
        return static_cast<std::size_t>(key >> (kWidth - Bits));
    };
    thread_local std::vector<std::uint32_t> count;
    count.assign(std::size_t{1} << Bits, 0);
    for (std::size_t t = 0; t < m; ++t) ++count[bucket(a[t])];
    std::size_t below = 0, e = 0;
    while (below + count[e] <= k) below += count[e++];
    std::size_t n = 0;  // the bucket's numbers, moved to the front
    for (std::size_t t = 0; t < m; ++t)
        if (bucket(a[t]) == e) std::swap(a[n++], a[t]);
    const auto r = static_cast<std::ptrdiff_t>(k - below);
    std::nth_element(a, a + r, a + n);
    return a[r];
}

// The same for finite numbers (a[0 .. m) reordered, k < m) by linear buckets
// between their minimum and maximum. Where the numbers share a few binary
// orders of magnitude (the refinement's 4096 absolute residuals), the
// leading bits above hold hardly more than the exponent and put a third of
// them in one bucket; 2048 linear buckets leave a few dozen. Measured on
// 4096 absolute normal residuals with 2 % outliers ten times larger: 33 us
// with rank_value<12>, 11 us here, the same value.
template <class T>
T rank_value_linear(T* a, std::size_t m, std::size_t k) {
    static_assert(std::is_floating_point_v<T>);
    constexpr std::size_t kBuckets = 2048;
    T lo = a[0], hi = a[0];
    for (std::size_t t = 1; t < m; ++t) lo = std::min(lo, a[t]), hi = std::max(hi, a[t]);
    if (!(hi > lo)) return lo;  // all equal
    const T scale = T(kBuckets - 1) / (hi - lo);
    // Monotone in the value ((x - lo) and the product round monotonically),
    // so a bucket holds a contiguous range of ranks; clamped for safety.
    auto bucket = [&](T x) {
        const T q = (x - lo) * scale;
        return q < T(kBuckets) ? static_cast<std::size_t>(q) : kBuckets - 1;
    };
    std::uint32_t count[kBuckets] = {};
    for (std::size_t t = 0; t < m; ++t) ++count[bucket(a[t])];
    std::size_t below = 0, e = 0;
    while (below + count[e] <= k) below += count[e++];
    std::size_t n = 0;
    for (std::size_t t = 0; t < m; ++t)
        if (bucket(a[t]) == e) std::swap(a[n++], a[t]);
    const auto r = static_cast<std::ptrdiff_t>(k - below);
    std::nth_element(a, a + r, a + n);
    return a[r];
}

// The value of rank k among the m floats that each(f) passes to f, one by
// one, in any order but the same on both calls: what std::nth_element would
// give on them, found without storing them. The first pass counts the top 16
// bits of each number's order-preserving key, the second the low 16 bits of
// the numbers in the one bucket holding rank k; the rank's key is then known
// whole. (The noise estimate's 2 million absolute differences of neighbours
// were stored and partially sorted: 60 ms, a quarter of the detection's
// preprocessing at `medium` 1/2.) k < m, m the count each passes.
template <class Each>
float rank_value_streamed(std::size_t k, Each&& each) {
    auto key = [](float x) {
        std::uint32_t b;
        std::memcpy(&b, &x, sizeof b);
        return (b & 0x80000000u) ? ~b : b | 0x80000000u;  // increasing with x
    };
    thread_local std::vector<std::uint32_t> count;
    count.assign(std::size_t{1} << 16, 0);
    each([&](float x) { ++count[key(x) >> 16]; });
    std::size_t below = 0;
    std::uint32_t hi = 0;
    while (below + count[hi] <= k) below += count[hi++];
    count.assign(std::size_t{1} << 16, 0);
    each([&](float x) {
        const std::uint32_t q = key(x);
        if ((q >> 16) == hi) ++count[q & 0xffffu];
    });
    std::uint32_t lo = 0;
    while (below + count[lo] <= k) below += count[lo++];
    const std::uint32_t q = (hi << 16) | lo;
    const std::uint32_t b = (q & 0x80000000u) ? q & 0x7fffffffu : ~q;
    float x;
    std::memcpy(&x, &b, sizeof x);
    return x;
}

}  // namespace tomodem
