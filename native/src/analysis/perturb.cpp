// Type I, II, III perturbations of Sec. V (tomodem/perturb.hpp).
#include "tomodem/perturb.hpp"

#include <algorithm>
#include <cmath>
#include <vector>
#include <nlohmann/json.hpp>

#include "tomodem/error.hpp"

namespace tomodem {

namespace {

std::uint64_t splitmix64(std::uint64_t& x) {
    std::uint64_t z = (x += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

// xoshiro256** seeded by splitmix64, with a normal deviate from the polar
// method: the same numbers on every platform (std::normal_distribution is
// implementation-defined).
class BeadStream {
public:
    BeadStream(std::uint64_t seed, std::int64_t id) {
        std::uint64_t x = seed;
        const std::uint64_t mix = splitmix64(x) ^ std::uint64_t(id) * 0xD1B54A32D192ED03ull;
        std::uint64_t y = mix;
        for (auto& s : s_) s = splitmix64(y);
    }
    double uniform() {  // in [0, 1)
        return double(next() >> 11) * 0x1.0p-53;
    }
    double normal() {
        if (has_spare_) {
            has_spare_ = false;
            return spare_;
        }
        double u, v, s;
        do {
            u = 2 * uniform() - 1;
            v = 2 * uniform() - 1;
            s = u * u + v * v;
        } while (s >= 1 || s == 0);
        const double m = std::sqrt(-2 * std::log(s) / s);
        spare_ = v * m;
        has_spare_ = true;
        return u * m;
    }

private:
    static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
    std::uint64_t next() {
        const std::uint64_t r = rotl(s_[1] * 5, 7) * 9;
        const std::uint64_t t = s_[1] << 17;
        s_[2] ^= s_[0];
        s_[3] ^= s_[1];
        s_[1] ^= s_[2];
        s_[0] ^= s_[3];
        s_[2] ^= t;
        s_[3] = rotl(s_[3], 45);
        return r;
    }
    std::uint64_t s_[4];
    double spare_ = 0;
    bool has_spare_ = false;
};

}  // namespace

PerturbationType parse_perturbation_type(const std::string& s) {
    if (s == "I" || s == "1") return PerturbationType::I;
    if (s == "II" || s == "2") return PerturbationType::II;
    if (s == "III" || s == "3") return PerturbationType::III;
    throw InvalidInput("--type: '" + s + "' is not one of I, II, III");
}

std::string to_string(PerturbationType t) {
    switch (t) {
        case PerturbationType::I: return "I";
        case PerturbationType::II: return "II";
        default: return "III";
    }
}

double type2_bias_um(double mean_r, double mean_r2, double eps) {
    if (!std::isfinite(eps) || !(eps > 0)) {
        throw InvalidInput("type II perturbation: epsilon must be a positive number, got " + std::to_string(eps));
    }
    if (!(mean_r > 0) || !std::isfinite(mean_r) || !(mean_r2 > 0) || !std::isfinite(mean_r2)) {
        throw InvalidInput("type II perturbation: the bead radii give no valid moments");
    }
    // Eq. (6): f(mu) = -2 mu^3 + 3 (<r^2> + eps^2) mu + 3 <r> eps^2.
    const auto f = [&](double mu) { return -2 * mu * mu * mu + 3 * (mean_r2 + eps * eps) * mu + 3 * mean_r * eps * eps; };
    double lo = -eps, hi = 0.0;
    if (!(f(lo) < 0 && f(hi) > 0)) {
        throw InvalidInput("type II perturbation: no root of the zero-volume-change cubic lies in (-eps, 0) for eps = " +
                           std::to_string(eps) + " um");
    }
    for (int it = 0; it < 200 && hi - lo > 0; ++it) {
        const double mid = 0.5 * (lo + hi);
        if (mid <= lo || mid >= hi) break;
        (f(mid) < 0 ? lo : hi) = mid;
    }
    const double mu = 0.5 * (lo + hi);
    if (!(mu > -eps && mu < 0)) {
        throw InvalidInput("type II perturbation: the root mu = " + std::to_string(mu) +
                           " um leaves no variance for eps = " + std::to_string(eps) + " um");
    }
    return mu;
}

Perturbation perturb_beads(const BeadList& beads, PerturbationType type, double eps_um, std::uint64_t seed) {
    if (!std::isfinite(eps_um) || eps_um < 0) {
        throw InvalidInput("perturbation: epsilon must be >= 0, got " + std::to_string(eps_um));
    }
    if (beads.empty()) throw InvalidInput("perturbation: the bead list is empty");
    Perturbation p;
    p.type = type;
    p.eps_um = eps_um;
    p.seed = seed;
    std::vector<double> radii;
    radii.reserve(beads.size());
    for (const auto& b : beads) {
        if (!(b.radius_um > 0) || !std::isfinite(b.radius_um)) {
            throw InvalidInput("perturbation: bead " + std::to_string(b.id) + " has a non-positive radius");
        }
        radii.push_back(b.radius_um);
    }
    // Summed in sorted order: the moments, and so mu, do not depend on the list's order.
    std::sort(radii.begin(), radii.end());
    double s1 = 0, s2 = 0;
    for (double r : radii) {
        s1 += r;
        s2 += r * r;
    }
    p.mean_r_um = s1 / double(beads.size());
    p.mean_r2_um2 = s2 / double(beads.size());
    if (type == PerturbationType::I) {
        p.sigma_um = eps_um;
    } else if (type == PerturbationType::II) {
        if (eps_um > 0) {
            p.mu_um = type2_bias_um(p.mean_r_um, p.mean_r2_um2, eps_um);
            p.sigma_um = std::sqrt(std::max(0.0, eps_um * eps_um - p.mu_um * p.mu_um));
        }
    } else {
        p.sigma_um = eps_um / std::sqrt(3.0);
    }
    p.beads = beads;
    for (auto& b : p.beads) {
        BeadStream rng(seed, b.id);
        if (type == PerturbationType::III) {
            for (auto& x : b.centre_um) x += p.sigma_um * rng.normal();
            continue;
        }
        const double r0 = b.radius_um;
        for (int tries = 0;; ++tries) {
            const double r = r0 + p.mu_um + p.sigma_um * rng.normal();
            if (r >= 0.1 * r0) {
                b.radius_um = r;
                break;
            }
            ++p.redraws;
            if (tries > 10000) {
                throw InvalidInput("perturbation: epsilon " + std::to_string(eps_um) + " um is so large that bead " +
                                   std::to_string(b.id) + " never drew a radius above 10% of its own");
            }
        }
    }
    return p;
}

std::string format_perturbation_json(const Perturbation& p) {
    nlohmann::json j;
    j["type"] = to_string(p.type);
    j["eps_um"] = p.eps_um;
    j["seed"] = p.seed;
    j["n_beads"] = p.beads.size();
    j["mu_um"] = p.mu_um;
    j["sigma_um"] = p.sigma_um;
    j["mean_radius_um"] = p.mean_r_um;
    j["mean_radius2_um2"] = p.mean_r2_um2;
    j["redraws"] = p.redraws;
    if (p.type == PerturbationType::II) {
        j["root"] = "the root of -2mu^3 + 3(<r^2>+eps^2)mu + 3<r>eps^2 = 0 in (-eps, 0) (the middle one, -> 0 as eps -> 0)";
    }
    j["redraw_rule"] = "a radius below 10% of the original is drawn again";
    return j.dump(2) + "\n";
}

}  // namespace tomodem
