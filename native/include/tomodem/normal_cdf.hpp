// The standard normal CDF Phi(u) and density g(u) = exp(-u^2/2) / sqrt(2 pi)
// from one exponential, branch-free so that a loop over samples vectorises
// (the refinement evaluates both for every shell voxel and LM step: most of
// its time). Inline: each caller's target (baseline x86-64, an AVX2 or an AVX-512 clone)
// compiles its own copy.
#pragma once

#include <bit>
#include <cmath>
#include <cstdint>

namespace tomodem {

// exp(x) for x <= 0 (0 below -708, where the double underflows): Cody-Waite
// reduction x = n ln2 + r, |r| <= ln2 / 2, and the degree-12 Taylor polynomial
// of e^r (remainder below 2e-17 relative); the scale 2^n is built in the
// exponent bits, rounded through the 1.5 x 2^52 shifter. Relative error
// below 4e-16 against std::exp (tests/native/spheres/test_normal_cdf.cpp).
inline double exp_nonpositive(double x) {
    const bool under = x < -708.0;
    x = under ? -708.0 : x;
    constexpr double kLog2e = 1.4426950408889634, kShifter = 6755399441055744.0;  // 1.5 x 2^52
    constexpr double kLn2Hi = 6.93147180369123816490e-01, kLn2Lo = 1.90821492927058770002e-10;
    double kd = x * kLog2e + kShifter;
    const std::uint64_t ki = std::bit_cast<std::uint64_t>(kd);
    kd -= kShifter;
    const double r = (x - kd * kLn2Hi) - kd * kLn2Lo;
    double p = 1.0 / 479001600.0;
    p = p * r + 1.0 / 39916800.0;
    p = p * r + 1.0 / 3628800.0;
    p = p * r + 1.0 / 362880.0;
    p = p * r + 1.0 / 40320.0;
    p = p * r + 1.0 / 5040.0;
    p = p * r + 1.0 / 720.0;
    p = p * r + 1.0 / 120.0;
    p = p * r + 1.0 / 24.0;
    p = p * r + 1.0 / 6.0;
    p = p * r + 0.5;
    p = p * r + 1.0;
    p = p * r + 1.0;
    const double scale = std::bit_cast<double>((ki + 1023u) << 52);  // 2^n, n = low bits of ki
    return under ? 0.0 : p * scale;
}

struct PhiG {
    double Phi, g;
};

// Phi(u) and g(u): the rational approximations of erf and erfc of Cephes
// ndtr.c (S. L. Moshier, Cephes Math Library 2.2, BSD; as in SciPy), where
// erfc(x) = exp(-x^2) P/Q shares g's exponential (x = |u| / sqrt 2). All
// three branches are evaluated and the one that holds is selected before the
// single division. Against 0.5 std::erfc(-u / sqrt 2): absolute error of Phi
// below 3e-16, relative below 2e-14 for |u| < 8 and 3e-13 for |u| < 37.5;
// beyond, where Phi is below 1e-300, it is 0 (tests/native/spheres/test_normal_cdf.cpp).
inline PhiG phi_g(double u) {
    constexpr double kInvSqrt2Pi = 0.3989422804014327, kInvSqrt2 = 0.7071067811865476;
    const double e = exp_nonpositive(-0.5 * u * u);
    const double x = u * kInvSqrt2;
    const double z = std::abs(x);
    // |x| < 1: erf(x) = x T(x^2) / U(x^2)
    const double t = x * x;
    const double n1 = x * ((((9.60497373987051638749E0 * t + 9.00260197203842689217E1) * t + 2.23200534594684319226E3) * t +
                            7.00332514112805075473E3) * t + 5.55923013010394962768E4);
    const double d1 = ((((t + 3.35617141647503099647E1) * t + 5.21357949780152679795E2) * t + 4.59432382970980127987E3) * t +
                       2.26290000613890934246E4) * t + 4.92673942608635921086E4;
    // 1 <= |x| < 8: erfc(x) = exp(-x^2) P(x) / Q(x)
    const double n2 = (((((((2.46196981473530512524E-10 * z + 5.64189564831068821977E-1) * z + 7.46321056442269912687E0) * z +
                           4.86371970985681366614E1) * z + 1.96520832956077098242E2) * z + 5.26445194995477358631E2) * z +
                         9.34528527171957607540E2) * z + 1.02755188689515710272E3) * z + 5.57535335369399327526E2;
    const double d2 = (((((((z + 1.32281951154744992508E1) * z + 8.67072140885989742329E1) * z + 3.54937778887819891062E2) * z +
                          9.75708501743205489753E2) * z + 1.82390916687909736289E3) * z + 2.24633760818710981792E3) * z +
                       1.65666309194161350182E3) * z + 5.57535340817727675546E2;
    // |x| >= 8: erfc(x) = exp(-x^2) R(x) / S(x)
    const double n3 = ((((5.64189583547755073984E-1 * z + 1.27536670759978104416E0) * z + 5.01905042251180477414E0) * z +
                        6.16021097993053585195E0) * z + 7.40974269950448939160E0) * z + 2.97886665372100240670E0;
    const double d3 = (((((z + 2.26052863220117276590E0) * z + 9.39603524938001434673E0) * z + 1.20489539808096656605E1) * z +
                        1.70814450747565897222E1) * z + 9.60896809063285878198E0) * z + 3.36907645100081516050E0;
    const bool small = z < 1.0, mid = z < 8.0;
    const double num = small ? n1 : (mid ? n2 : n3);
    const double den = small ? d1 : (mid ? d2 : d3);
    const double q = num / den;
    const double ec = e * q;  // erfc(|x|) where |x| >= 1
    const double tail = x < 0 ? 0.5 * ec : 1.0 - 0.5 * ec;
    return {small ? 0.5 + 0.5 * q : tail, kInvSqrt2Pi * e};
}

// Phi(u) and g(u) at a seventh of the cost, for the refinement's model: the
// erfc of Abramowitz & Stegun 7.1.26 (Handbook of Mathematical Functions,
// 1964; Hastings' approximation), erfc(x) = t (a1 + t (a2 + ... + t a5))
// exp(-x^2), t = 1 / (1 + p x), sharing g's exponential. Absolute error of
// Phi below 1e-7 for every u (tests/native/spheres/test_normal_cdf.cpp): a
// model of 15 gray levels of contrast is then off by under 2e-6 gray, against
// a noise of 14 gray at the paper's CNR, and the error is a smooth function
// of u, so the fit converges as with phi_g.
inline PhiG phi_g_fast(double u) {
    constexpr double kInvSqrt2Pi = 0.3989422804014327, kInvSqrt2 = 0.7071067811865476;
    constexpr double p = 0.3275911, a1 = 0.254829592, a2 = -0.284496736, a3 = 1.421413741, a4 = -1.453152027,
                     a5 = 1.061405429;
    const double e = exp_nonpositive(-0.5 * u * u);
    const double t = 1.0 / (1.0 + p * kInvSqrt2 * std::abs(u));
    const double ec = t * (a1 + t * (a2 + t * (a3 + t * (a4 + t * a5)))) * e;  // erfc(|u| / sqrt 2)
    return {u < 0 ? 0.5 * ec : 1.0 - 0.5 * ec, kInvSqrt2Pi * e};
}

}  // namespace tomodem
