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

}  // namespace tomodem
