// Perturbations of a bead list exactly as Tsukahara et al., Phys. Rev. E 77,
// 061306 (2008), Sec. V defines them, for the sensitivity analysis:
//
//   type I    r_i += N(0, eps^2)                        i.i.d. radius noise
//   type II   r_i += N(mu, eps^2 - mu^2), mu < 0         radius noise whose mean
//             volume change vanishes, eq. (6):
//             -2 mu^3 + 3 (<r^2> + eps^2) mu + 3 <r> eps^2 = 0
//   type III  c_i += N(0, eps^2/3 I)                     position noise, eps = sqrt(3) sigma
//
// Choice of root (type II). With f(mu) the cubic, f(0) = 3<r>eps^2 > 0 and
// f(-eps) = -eps (eps^2 - 3<r>eps + 3<r^2>) < 0 (the quadratic has discriminant
// 9<r>^2 - 12<r^2> <= -3<r>^2 < 0), so exactly one root lies in (-eps, 0): the
// middle root of the three, the one that tends to 0 as eps -> 0
// (mu ~ -<r> eps^2 / <r^2>), the only one with sigma^2 = eps^2 - mu^2 > 0. The
// other two are positive (mu > 0 is no bias towards smaller beads) or below
// -eps (sigma^2 < 0). It is found by bisection on [-eps, 0] to machine
// precision; an eps <= 0 or not finite, or a list whose moments give no root
// in that interval, is refused with InvalidInput.
//
// A perturbed radius below 10% of the original is drawn again (CONTRACT.md),
// the redraws are counted. Every bead draws from its own stream seeded by
// (seed, id), so a bead's perturbation depends only on the seed and its id,
// never on the list's order or the thread count; ids and status are kept.
#pragma once

#include <cstdint>
#include <string>

#include "tomodem/beads.hpp"

namespace tomodem {

enum class PerturbationType { I, II, III };
PerturbationType parse_perturbation_type(const std::string& s);  // "I", "II", "III" (or 1, 2, 3)
std::string to_string(PerturbationType t);

// mu of type II for mean radius <r> and mean square radius <r^2>.
double type2_bias_um(double mean_r_um, double mean_r2_um2, double eps_um);

struct Perturbation {
    BeadList beads;
    PerturbationType type = PerturbationType::I;
    double eps_um = 0.0;
    std::uint64_t seed = 0;
    double mu_um = 0.0;     // mean of the radius change (type II), else 0
    double sigma_um = 0.0;  // SD of the radius change (I, II) or of each centre coordinate (III)
    double mean_r_um = 0.0, mean_r2_um2 = 0.0;
    std::size_t redraws = 0;
};

Perturbation perturb_beads(const BeadList& beads, PerturbationType type, double eps_um, std::uint64_t seed);

// The <out>.json sidecar: type, eps, seed, mu, sigma, moments, redraws, root choice.
std::string format_perturbation_json(const Perturbation& p);

}  // namespace tomodem
