// The two selections of core/rank_value.hpp against std::nth_element: the
// same value of every rank, on residual-like numbers, ties, one value, and
// numbers of both signs and wide magnitudes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "core/rank_value.hpp"

namespace tomodem {
namespace {

std::vector<std::vector<double>> cases() {
    std::mt19937_64 g(7);
    std::normal_distribution<double> noise(0.0, 14.0);
    std::vector<std::vector<double>> out;
    std::vector<double> residuals(4096);  // absolute residuals, 2 % outliers ten times larger
    for (double& v : residuals) v = std::abs(noise(g)) * (g() % 50 == 0 ? 10.0 : 1.0);
    out.push_back(residuals);
    out.push_back(std::vector<double>(300, 2.5));                 // all equal
    out.push_back({1.0});                                          // one value
    std::vector<double> ties(1000);
    for (std::size_t i = 0; i < ties.size(); ++i) ties[i] = double(i % 7);  // many ties
    out.push_back(ties);
    std::vector<double> wide(2000);  // both signs, 1e-12 .. 1e12
    for (double& v : wide) v = (g() % 2 ? 1 : -1) * std::pow(10.0, double(g() % 25) - 12.0);
    out.push_back(wide);
    return out;
}

TEST(RankValue, BothSelectionsGiveWhatNthElementGives) {
    for (const auto& c : cases()) {
        for (std::size_t k : {std::size_t{0}, c.size() / 3, c.size() / 2, c.size() - 1}) {
            std::vector<double> want = c, a = c, b = c;
            std::nth_element(want.begin(), want.begin() + static_cast<std::ptrdiff_t>(k), want.end());
            EXPECT_EQ(rank_value<12>(a.data(), a.size(), k), want[k]) << c.size() << " values, rank " << k;
            EXPECT_EQ(rank_value_linear(b.data(), b.size(), k), want[k]) << c.size() << " values, rank " << k;
        }
    }
}

// The streamed selection sees floats only through a generator, twice: the
// same value as std::nth_element on the stored floats, for every case above
// (as floats: ties, one value, both signs, wide magnitudes), on discrete
// block-mean differences (multiples of 1/8, the noise estimate's case), and
// on negative zeros beside positive ones.
TEST(RankValue, StreamedSelectionGivesWhatNthElementGives) {
    auto float_cases = cases();
    std::vector<std::vector<float>> fc;
    for (const auto& c : float_cases) fc.emplace_back(c.begin(), c.end());
    std::mt19937_64 g(11);
    std::vector<float> eighths(100000);
    for (float& v : eighths) v = float(g() % 200) / 8.0f;
    fc.push_back(eighths);
    fc.push_back({0.0f, -0.0f, 0.0f, -0.0f, 1.0f, -1.0f});
    for (const auto& c : fc) {
        for (std::size_t k : {std::size_t{0}, c.size() / 3, c.size() / 2, c.size() - 1}) {
            std::vector<float> want = c;
            std::nth_element(want.begin(), want.begin() + static_cast<std::ptrdiff_t>(k), want.end());
            int passes = 0;
            const float got = rank_value_streamed(k, [&](auto&& f) {
                ++passes;
                for (float x : c) f(x);
            });
            EXPECT_EQ(passes, 2);
            // Equal as values and in sign: -0 and +0 compare equal, and
            // nth_element may give either where both are at rank k.
            EXPECT_EQ(got, want[k]) << c.size() << " values, rank " << k;
        }
    }
}

}  // namespace
}  // namespace tomodem
