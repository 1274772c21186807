// Perturbations of Sec. V (issue 7, item 3): the sample statistics of large
// perturbed sets against the formulas, the type II root, redraws, determinism.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <random>

#include "tomodem/error.hpp"
#include "tomodem/perturb.hpp"

namespace tomodem {
namespace {

// n beads with radii from N(275, 27) clipped to [150, 400] um (set 1 of Table I).
BeadList beads_of(std::size_t n, unsigned seed = 1) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> r(275, 27);
    BeadList out(n);
    for (std::size_t i = 0; i < n; ++i) {
        out[i].id = std::int64_t(i) + 1;
        out[i].centre_um = {double(i % 100) * 600.0, double(i / 100 % 100) * 600.0, double(i / 10000) * 600.0};
        out[i].radius_um = std::clamp(r(rng), 150.0, 400.0);
        out[i].status = i % 2 ? BeadStatus::Manual : BeadStatus::Auto;
    }
    return out;
}

struct Moments {
    double mean = 0, var = 0;
};
template <class F>
Moments moments(std::size_t n, F value) {
    double s = 0, s2 = 0;
    for (std::size_t i = 0; i < n; ++i) s += value(i);
    const double m = s / double(n);
    for (std::size_t i = 0; i < n; ++i) s2 += (value(i) - m) * (value(i) - m);
    return {m, s2 / double(n - 1)};
}

constexpr std::size_t kN = 200000;

TEST(Perturb, TypeIAddsZeroMeanRadiusNoiseOfVarianceEpsSquared) {
    const BeadList b = beads_of(kN);
    const double eps = 50;
    const Perturbation p = perturb_beads(b, PerturbationType::I, eps, 42);
    const Moments m = moments(kN, [&](std::size_t i) { return p.beads[i].radius_um - b[i].radius_um; });
    // Standard errors: eps/sqrt(n) for the mean, eps^2 sqrt(2/n) for the variance.
    EXPECT_NEAR(m.mean, 0.0, 4 * eps / std::sqrt(double(kN)));
    EXPECT_NEAR(m.var, eps * eps, 4 * eps * eps * std::sqrt(2.0 / kN));
    EXPECT_EQ(p.mu_um, 0.0);
    EXPECT_EQ(p.sigma_um, eps);
    // Positions, ids and status untouched.
    for (std::size_t i = 0; i < kN; i += 997) {
        EXPECT_EQ(p.beads[i].centre_um, b[i].centre_um);
        EXPECT_EQ(p.beads[i].id, b[i].id);
        EXPECT_EQ(p.beads[i].status, b[i].status);
    }
    // Type I grows the mean volume by 3<r>eps^2 per bead (eq. 6 with mu = 0).
    const Moments dv = moments(kN, [&](std::size_t i) {
        return std::pow(p.beads[i].radius_um, 3) - std::pow(b[i].radius_um, 3);
    });
    EXPECT_NEAR(dv.mean / (3 * p.mean_r_um * eps * eps), 1.0, 0.05);
}

TEST(Perturb, TypeIIRootSolvesTheCubicAndIsTheOneInMinusEpsToZero) {
    for (const double mr : {100.0, 230.0, 275.0}) {
        for (const double sd : {0.0, 16.0, 27.0}) {
            const double mr2 = mr * mr + sd * sd;
            for (const double eps : {0.5, 10.0, 55.0, 100.0, 300.0, 2000.0}) {
                const double mu = type2_bias_um(mr, mr2, eps);
                const double f = -2 * mu * mu * mu + 3 * (mr2 + eps * eps) * mu + 3 * mr * eps * eps;
                const double scale = 3 * mr * eps * eps;
                EXPECT_LT(std::fabs(f), 1e-9 * scale) << mr << " " << eps;
                EXPECT_LT(mu, 0.0);
                EXPECT_GT(mu, -eps);
            }
        }
    }
    // Small eps: mu = -<r> eps^2 / (<r^2> + eps^2) + O(mu^3 / <r^2>).
    const double mr2 = 275.0 * 275 + 27 * 27;
    const double mu = type2_bias_um(275, mr2, 1.0);
    EXPECT_NEAR(mu, -275.0 / (mr2 + 1.0), 1e-9 * std::fabs(mu));
}

TEST(Perturb, TypeIIHasBiasMuVarianceEpsSquaredMinusMuSquaredAndNoMeanVolumeChange) {
    const BeadList b = beads_of(kN, 2);
    const double eps = 60;
    const Perturbation p = perturb_beads(b, PerturbationType::II, eps, 7);
    EXPECT_LT(p.mu_um, 0.0);
    EXPECT_NEAR(p.sigma_um * p.sigma_um, eps * eps - p.mu_um * p.mu_um, 1e-9);
    EXPECT_LT(p.redraws, kN / 1000);  // only the smallest beads ever need one
    const Moments m = moments(kN, [&](std::size_t i) { return p.beads[i].radius_um - b[i].radius_um; });
    EXPECT_NEAR(m.mean, p.mu_um, 4 * p.sigma_um / std::sqrt(double(kN)));
    EXPECT_NEAR(m.var, p.sigma_um * p.sigma_um, 4 * p.sigma_um * p.sigma_um * std::sqrt(2.0 / kN));
    // Eq. (6): zero mean volume change, within 4 standard errors of the sample mean.
    const Moments dv = moments(kN, [&](std::size_t i) {
        return std::pow(p.beads[i].radius_um, 3) - std::pow(b[i].radius_um, 3);
    });
    EXPECT_NEAR(dv.mean, 0.0, 4 * std::sqrt(dv.var / double(kN)));
    // ... where type I of the same eps grows it by far more than that error.
    const Perturbation p1 = perturb_beads(b, PerturbationType::I, eps, 7);
    double dv1 = 0;
    for (std::size_t i = 0; i < kN; ++i) dv1 += std::pow(p1.beads[i].radius_um, 3) - std::pow(b[i].radius_um, 3);
    EXPECT_GT(dv1 / double(kN), 20 * std::sqrt(dv.var / double(kN)));
}

TEST(Perturb, TypeIIIAddsIsotropicPositionNoiseOfMeanSquareEpsSquared) {
    const BeadList b = beads_of(kN, 3);
    const double eps = 30;
    const Perturbation p = perturb_beads(b, PerturbationType::III, eps, 11);
    EXPECT_NEAR(p.sigma_um, eps / std::sqrt(3.0), 1e-12);
    double sq = 0;
    for (int c = 0; c < 3; ++c) {
        const Moments m = moments(kN, [&](std::size_t i) { return p.beads[i].centre_um[c] - b[i].centre_um[c]; });
        EXPECT_NEAR(m.mean, 0.0, 4 * p.sigma_um / std::sqrt(double(kN)));
        EXPECT_NEAR(m.var, eps * eps / 3, 4 * eps * eps / 3 * std::sqrt(2.0 / kN));
    }
    // Coordinates are uncorrelated, and E|dx|^2 = eps^2 (eps = sqrt(3) sigma).
    double cxy = 0;
    for (std::size_t i = 0; i < kN; ++i) {
        const double dx = p.beads[i].centre_um[0] - b[i].centre_um[0], dy = p.beads[i].centre_um[1] - b[i].centre_um[1],
                     dz = p.beads[i].centre_um[2] - b[i].centre_um[2];
        sq += dx * dx + dy * dy + dz * dz;
        cxy += dx * dy;
    }
    EXPECT_NEAR(sq / kN, eps * eps, 4 * eps * eps * std::sqrt(2.0 / (3 * kN)));
    EXPECT_NEAR(cxy / kN / (eps * eps / 3), 0.0, 4 / std::sqrt(double(kN)));
    for (std::size_t i = 0; i < kN; i += 991) EXPECT_EQ(p.beads[i].radius_um, b[i].radius_um);
}

TEST(Perturb, RadiiBelowTenPercentAreDrawnAgainAndCounted) {
    BeadList b = beads_of(20000, 4);
    for (auto& x : b) x.radius_um = 10;
    const Perturbation p = perturb_beads(b, PerturbationType::I, 8, 3);
    // P(10 + 8 Z < 1) = P(Z < -1.125) = 0.1303; draws until success are
    // geometric: 20000 * 0.1303 / 0.8697 = 2996 redraws expected (SD about 60).
    EXPECT_GT(p.redraws, 2700u);
    EXPECT_LT(p.redraws, 3300u);
    for (const auto& x : p.beads) EXPECT_GE(x.radius_um, 1.0);
    const auto j = nlohmann::json::parse(format_perturbation_json(p));
    EXPECT_EQ(j["redraws"], p.redraws);
    EXPECT_EQ(j["type"], "I");
}

TEST(Perturb, SameSeedSameBeadsWhateverTheOrderDifferentSeedDifferent) {
    const BeadList b = beads_of(1000, 5);
    const Perturbation a = perturb_beads(b, PerturbationType::II, 40, 99);
    BeadList rev(b.rbegin(), b.rend());
    const Perturbation r = perturb_beads(rev, PerturbationType::II, 40, 99);
    for (std::size_t i = 0; i < b.size(); ++i) EXPECT_EQ(a.beads[i].radius_um, r.beads[b.size() - 1 - i].radius_um);
    const Perturbation c = perturb_beads(b, PerturbationType::II, 40, 100);
    int same = 0;
    for (std::size_t i = 0; i < b.size(); ++i) same += a.beads[i].radius_um == c.beads[i].radius_um;
    EXPECT_EQ(same, 0);
}

TEST(Perturb, InvalidEpsilonAndTypesAreRefused) {
    const BeadList b = beads_of(10);
    EXPECT_THROW(perturb_beads(b, PerturbationType::I, -1, 1), InvalidInput);
    EXPECT_THROW(perturb_beads(b, PerturbationType::II, std::nan(""), 1), InvalidInput);
    EXPECT_THROW(type2_bias_um(275, 80000, 0.0), InvalidInput);
    EXPECT_THROW(type2_bias_um(275, 80000, -5), InvalidInput);
    EXPECT_THROW(type2_bias_um(0, 0, 5), InvalidInput);
    EXPECT_THROW(perturb_beads({}, PerturbationType::III, 10, 1), InvalidInput);
    EXPECT_THROW(parse_perturbation_type("IV"), InvalidInput);
    EXPECT_EQ(parse_perturbation_type("II"), PerturbationType::II);
    // eps = 0 is the identity.
    const Perturbation z = perturb_beads(b, PerturbationType::II, 0, 1);
    for (std::size_t i = 0; i < b.size(); ++i) EXPECT_EQ(z.beads[i].radius_um, b[i].radius_um);
}

}  // namespace
}  // namespace tomodem
