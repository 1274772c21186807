// The branch-free normal CDF and density of the refinement's model
// (tomodem/normal_cdf.hpp) against the C library, over the range the shell
// sees (|u| up to 40 blur widths) and beyond, where it must not overflow.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "tomodem/normal_cdf.hpp"

namespace tomodem {
namespace {

TEST(NormalCdf, ExponentOfNonPositiveArgumentsMatchesTheLibraryToTwoUlp) {
    double worst = 0;
    for (double x = 0.0; x >= -708.0; x -= 0.001953125 * 3.1) {
        const double want = std::exp(x), got = exp_nonpositive(x);
        worst = std::max(worst, std::abs(got - want) / want);
    }
    EXPECT_LT(worst, 4e-16);
    EXPECT_EQ(exp_nonpositive(0.0), 1.0);
    EXPECT_EQ(exp_nonpositive(-709.0), 0.0);  // below the double's range: 0, not garbage
    EXPECT_EQ(exp_nonpositive(-1e300), 0.0);
}

TEST(NormalCdf, PhiAndDensityMatchErfcOverTheShellAndTheTails) {
    double worst_abs = 0, worst_rel8 = 0, worst_rel40 = 0, worst_g = 0;
    for (double u = -40.0; u <= 40.0; u += 1e-3 * 1.37) {
        const PhiG pg = phi_g(u);
        const double want = 0.5 * std::erfc(-u / std::numbers::sqrt2);
        const double gw = std::exp(-0.5 * u * u) / std::sqrt(2 * std::numbers::pi);
        worst_abs = std::max(worst_abs, std::abs(pg.Phi - want));
        // Relative error while exp(-u^2/2) is a normal double (|u| < 37.6);
        // beyond, Phi is below 1e-300 and returned as 0.
        if (std::abs(u) < 37.5 && want > 0) {
            double& worst_rel = std::abs(u) < 8 ? worst_rel8 : worst_rel40;
            worst_rel = std::max(worst_rel, std::abs(pg.Phi - want) / want);
        }
        if (gw > 1e-300) worst_g = std::max(worst_g, std::abs(pg.g - gw) / gw);
    }
    EXPECT_LT(worst_abs, 3e-16);
    EXPECT_LT(worst_rel8, 2e-14);
    EXPECT_LT(worst_rel40, 3e-13);
    EXPECT_LT(worst_g, 1e-15);
    // Far tails: 0 and 1 exactly, no NaN from the underflowed exponential.
    EXPECT_EQ(phi_g(-60.0).Phi, 0.0);
    EXPECT_EQ(phi_g(60.0).Phi, 1.0);
    EXPECT_EQ(phi_g(0.0).Phi, 0.5);
}

// The model's fast variant: absolute error of Phi under 1e-7 everywhere (what
// the fit needs: 2e-6 gray on a 15-gray edge), the same density, and Phi
// smooth and monotone, so the fit's cost has no steps.
TEST(NormalCdf, FastPhiIsWithinATenthOfAMillionthAndMonotone) {
    double worst_abs = 0, worst_g = 0, last = -1.0;
    bool monotone = true;
    for (double u = -40.0; u <= 40.0; u += 1e-3 * 1.37) {
        const PhiG f = phi_g_fast(u), a = phi_g(u);
        worst_abs = std::max(worst_abs, std::abs(f.Phi - 0.5 * std::erfc(-u / std::numbers::sqrt2)));
        if (a.g > 1e-300) worst_g = std::max(worst_g, std::abs(f.g - a.g) / a.g);
        monotone = monotone && f.Phi >= last;
        last = f.Phi;
    }
    EXPECT_LT(worst_abs, 1e-7);
    EXPECT_GT(worst_abs, 1e-9);  // it is an approximation: this test must see it
    EXPECT_EQ(worst_g, 0.0);     // the same exponential
    EXPECT_TRUE(monotone);
    EXPECT_EQ(phi_g_fast(-60.0).Phi, 0.0);
    EXPECT_EQ(phi_g_fast(60.0).Phi, 1.0);
    EXPECT_NEAR(phi_g_fast(0.0).Phi, 0.5, 1e-7);
}

}  // namespace
}  // namespace tomodem
