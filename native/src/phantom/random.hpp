// Deterministic random numbers for the phantom: a SplitMix64 stream for
// sequential draws (packing, artifact lists) and a counter-based hash for
// per-voxel noise, so a voxel's noise depends only on (seed, voxel index),
// never on the thread or slab that renders it. Own uniform/normal transforms:
// std:: distributions differ between standard libraries.
#pragma once

#include <cmath>
#include <cstdint>
#include <numbers>

namespace tomodem::phantom_detail {

inline std::uint64_t mix64(std::uint64_t z) {
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

// Hash of a seed and a counter: independent streams for independent uses.
inline std::uint64_t hash2(std::uint64_t seed, std::uint64_t n) {
    return mix64(mix64(seed + 0x9e3779b97f4a7c15ULL) ^ (n * 0xd1b54a32d192ed03ULL));
}

class Rng {
public:
    explicit Rng(std::uint64_t seed) : state_(mix64(seed ^ 0x5851f42d4c957f2dULL)) {}
    std::uint64_t next() {
        state_ += 0x9e3779b97f4a7c15ULL;
        return mix64(state_);
    }
    // Uniform in [0, 1).
    double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
    double uniform(double a, double b) { return a + (b - a) * uniform(); }
    double normal() {
        // Box-Muller; one value per call keeps the stream simple to reason about.
        const double u1 = 1.0 - uniform();  // (0, 1]
        const double u2 = uniform();
        return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
    }
    int below(int n) { return static_cast<int>(uniform() * n); }

private:
    std::uint64_t state_;
};

}  // namespace tomodem::phantom_detail
