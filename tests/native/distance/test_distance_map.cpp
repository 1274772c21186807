// Exact Euclidean distance map: against brute force, on anisotropic voxels, in
// 2D (one slice), without background, and bit-identical for any thread count.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <cstring>

#include "tomodem/distance.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace tomodem {
namespace {

Volume<uint8_t> random_binary(Dims d, Spacing s, double bg_fraction, unsigned seed) {
    Volume<uint8_t> b(d, s, 255);
    std::mt19937 rng(seed);
    std::bernoulli_distribution bg(bg_fraction);
    for (auto& v : b.values()) v = bg(rng) ? 0 : 255;
    return b;
}

// Distance from each foreground voxel centre to the nearest background voxel centre.
Volume<float> brute_force(const Volume<uint8_t>& b) {
    const Spacing s = b.spacing();
    Volume<float> out(b.dims(), s, 0.0f);
    for (std::size_t k = 0; k < b.nz(); ++k)
        for (std::size_t j = 0; j < b.ny(); ++j)
            for (std::size_t i = 0; i < b.nx(); ++i) {
                if (!b(i, j, k)) continue;
                double best = std::numeric_limits<double>::infinity();
                for (std::size_t z = 0; z < b.nz(); ++z)
                    for (std::size_t y = 0; y < b.ny(); ++y)
                        for (std::size_t x = 0; x < b.nx(); ++x) {
                            if (b(x, y, z)) continue;
                            const double dx = (double(x) - double(i)) * s.x, dy = (double(y) - double(j)) * s.y,
                                         dz = (double(z) - double(k)) * s.z;
                            best = std::min(best, dx * dx + dy * dy + dz * dz);
                        }
                out(i, j, k) = static_cast<float>(std::sqrt(best));
            }
    return out;
}

TEST(SquaredDistance1D, MatchesBruteForceOnRandomSites) {
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> U(0.0f, 50.0f);
    std::bernoulli_distribution site(0.2);
    std::vector<float> f(57);
    for (auto& x : f) x = site(rng) ? U(rng) : std::numeric_limits<float>::infinity();
    std::vector<float> out(f.size());
    std::vector<int> v;
    std::vector<double> z;
    squared_distance_1d(f, out, 1.7, v, z);
    for (std::size_t p = 0; p < f.size(); ++p) {
        double best = std::numeric_limits<double>::infinity();
        for (std::size_t q = 0; q < f.size(); ++q) {
            const double d = 1.7 * (double(p) - double(q));
            best = std::min(best, d * d + f[q]);
        }
        EXPECT_NEAR(out[p], best, 1e-3 * std::max(1.0, best)) << "p = " << p;
    }
}

TEST(DistanceMap, MatchesBruteForceWithAnisotropicSpacing) {
    const auto b = random_binary(Dims{13, 11, 9}, Spacing{1.0, 1.5, 2.5}, 0.08, 11);
    const auto d = distance_map(b);
    const auto e = brute_force(b);
    for (std::size_t p = 0; p < b.size(); ++p) EXPECT_NEAR(d.data()[p], e.data()[p], 1e-4) << "voxel " << p;
}

TEST(DistanceMap, SingleAirVoxelGivesEuclideanNorm) {
    Volume<uint8_t> b(Dims{21, 17, 15}, Spacing{4, 4, 4}, 255);
    b(10, 8, 7) = 0;
    const auto d = distance_map(b);
    EXPECT_FLOAT_EQ(d(10, 8, 7), 0.0f);
    EXPECT_FLOAT_EQ(d(13, 12, 7), 20.0f);  // 4 um x (3, 4, 0)
    EXPECT_NEAR(d(0, 0, 0), 4.0 * std::sqrt(100.0 + 64.0 + 49.0), 1e-3);
}

TEST(DistanceMap, OneSliceVolumeIsTheExact2DMap) {
    const auto b = random_binary(Dims{23, 19, 1}, Spacing{2, 3, 5}, 0.05, 5);
    const auto d = distance_map(b);
    const auto e = brute_force(b);
    for (std::size_t p = 0; p < b.size(); ++p) EXPECT_NEAR(d.data()[p], e.data()[p], 1e-4);
}

TEST(DistanceMap, AllGlassHasNoBackgroundAndInfiniteDistances) {
    Volume<uint8_t> b(Dims{5, 4, 3}, Spacing{}, 255);
    EXPECT_FALSE(has_background(b));
    const auto d = distance_map(b);
    for (float v : d.values()) EXPECT_TRUE(std::isinf(v));
    b(0, 0, 0) = 0;
    EXPECT_TRUE(has_background(b));
}

TEST(DistanceMap, EmptyVolumeAndBadSpacing) {
    EXPECT_EQ(distance_map(Volume<uint8_t>(Dims{0, 0, 0})).size(), 0u);
    Volume<uint8_t> b(Dims{3, 3, 3}, Spacing{1, 0, 1}, 255);
    EXPECT_THROW(distance_map(b), InvalidInput);
}

TEST(DistanceMap, BitIdenticalForOneAndTwoThreads) {
    const auto b = random_binary(Dims{70, 45, 33}, Spacing{1, 1, 1.3}, 0.01, 9);
#ifdef _OPENMP
    const int before = omp_get_max_threads();
    omp_set_num_threads(1);
    const auto d1 = distance_map(b);
    omp_set_num_threads(2);
    const auto d2 = distance_map(b);
    omp_set_num_threads(before);
#else
    const auto d1 = distance_map(b), d2 = distance_map(b);
#endif
    ASSERT_EQ(d1.size(), d2.size());
    EXPECT_EQ(0, std::memcmp(d1.data(), d2.data(), d1.size() * sizeof(float)));
}

}  // namespace
}  // namespace tomodem
