// Radius bins -> LIGGGHTS atom types, and the per-type-pair hooke/stiffness
// table that reproduces TomoDEM's per-pair contact law (liggghts.hpp).
//
// TomoDEM: k = m_eff K, K = (pi^2 + ln^2 e) / t^2; gamma = 2 m_eff a, a = -ln(e)/t
// (docs/dem.md). hooke/stiffness: k per type pair, gamma per type pair times the
// pair's own m_eff, so a is exact and the pair sees K' = k / m_eff = K / mu with
// mu = m_eff / m_design. A bin's design mass is the geometric mean of the
// extreme effective masses it has to serve, so mu lies in [1/q, q].
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "tomodem/error.hpp"
#include "tomodem/liggghts.hpp"

namespace tomodem {

namespace {

constexpr double kPi = 3.14159265358979323846;

double bead_mass_kg(double radius_um, double density_kg_m3) {
    const double r = radius_um * 1e-6;
    return density_kg_m3 * 4.0 / 3.0 * kPi * r * r * r;
}

double effective_mass(double a, double b) {
    return a * b / (a + b);
}

struct LawPair {
    double e_n, t_n, e_t, t_t;
};

// Worst relative error of e and t (normal and tangential) for mu in [1/q, q].
OscillatorError worst_error(const LawPair& law, double q) {
    OscillatorError w;
    for (double mu : {q, 1.0 / q}) {
        for (const auto& [e, t] : {std::pair{law.e_n, law.t_n}, std::pair{law.e_t, law.t_t}}) {
            const OscillatorError o = binned_oscillator_error(e, t, mu);
            w.restitution_rel = std::max(w.restitution_rel, o.restitution_rel);
            w.contact_time_rel = std::max(w.contact_time_rel, o.contact_time_rel);
        }
    }
    return w;
}

// Greedy bins over sorted masses: a bin holds masses within a factor q^2 of its
// lightest, so a design mass sqrt(lo hi) is within q of all of them.
std::vector<std::size_t> greedy_bin_starts(const std::vector<double>& sorted_mass, double q) {
    std::vector<std::size_t> starts;
    const double span = q * q * (1.0 + 1e-12);
    for (std::size_t i = 0; i < sorted_mass.size();) {
        starts.push_back(i);
        const double limit = sorted_mass[i] * span;
        std::size_t j = i + 1;
        while (j < sorted_mass.size() && sorted_mass[j] <= limit) ++j;
        i = j;
    }
    return starts;
}

void check_material(const Material& m) {
    const auto bad = [](const std::string& key, double v, const std::string& why) {
        throw InvalidInput("scene material." + key + " = " + std::to_string(v) + ": " + why);
    };
    if (!(m.restitution > 0.0 && m.restitution <= 1.0)) bad("restitution", m.restitution, "must lie in (0, 1]");
    if (!(m.contact_time_s > 0.0) || !std::isfinite(m.contact_time_s))
        bad("contact_time_s", m.contact_time_s, "must be positive");
    if (!(m.density_kg_m3 > 0.0) || !std::isfinite(m.density_kg_m3))
        bad("density_kg_m3", m.density_kg_m3, "must be positive");
    if (!(m.friction >= 0.0) || !std::isfinite(m.friction)) bad("friction", m.friction, "must be >= 0");
    const double et = liggghts_tangential_restitution(m), tt = liggghts_tangential_contact_time_s(m);
    if (!(et > 0.0 && et <= 1.0)) bad("tangential_restitution", et, "must lie in (0, 1]");
    if (!(tt > 0.0) || !std::isfinite(tt)) bad("tangential_contact_time_s", tt, "must be positive");
}

}  // namespace

double liggghts_tangential_restitution(const Material& m) {
    return m.tangential_restitution < 0.0 ? m.restitution : m.tangential_restitution;
}

double liggghts_tangential_contact_time_s(const Material& m) {
    return m.tangential_contact_time_s < 0.0 ? m.contact_time_s : m.tangential_contact_time_s;
}

OscillatorError binned_oscillator_error(double restitution, double contact_time_s, double mass_ratio) {
    const double L = std::log(restitution);
    const double a = -L / contact_time_s;
    const double K = (kPi * kPi + L * L) / (contact_time_s * contact_time_s);
    const double w2 = K / mass_ratio - a * a;
    if (!(w2 > 0.0)) {  // overdamped: no rebound at all
        return {1.0, std::numeric_limits<double>::infinity()};
    }
    const double t = kPi / std::sqrt(w2);
    const double e = std::exp(-a * t);
    return {std::fabs(e / restitution - 1.0), std::fabs(t / contact_time_s - 1.0)};
}

LiggghtsBinning bin_radii_for_liggghts(const Scene& scene, const std::vector<bool>& frozen,
                                       const LiggghtsExportOptions& options) {
    const Material& mat = scene.material;
    check_material(mat);
    if (scene.beads.empty()) throw InvalidInput("scene has no beads");
    if (frozen.size() != scene.beads.size()) throw InvalidInput("frozen flags do not match the beads");
    if (!(options.tolerance_rel > 0.0)) throw InvalidInput("LIGGGHTS export tolerance must be positive");
    if (options.max_radius_bins < 1) throw InvalidInput("LIGGGHTS export max radius bins must be >= 1");
    const LawPair law{mat.restitution, mat.contact_time_s, liggghts_tangential_restitution(mat),
                      liggghts_tangential_contact_time_s(mat)};

    const std::size_t n = scene.beads.size();
    std::vector<std::size_t> order(n);
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return scene.beads[a].radius_um < scene.beads[b].radius_um; });
    std::vector<double> mass(n);
    for (std::size_t i = 0; i < n; ++i) mass[i] = bead_mass_kg(scene.beads[order[i]].radius_um, mat.density_kg_m3);

    // Largest mass ratio q the tolerance allows (errors grow with |ln mu|).
    const auto meets = [&](double q) {
        const OscillatorError w = worst_error(law, q);
        return w.restitution_rel <= options.tolerance_rel && w.contact_time_rel <= options.tolerance_rel;
    };
    double lo = 0.0, hi = 1.0;  // bracket on ln q
    if (meets(std::exp(hi))) {
        lo = hi;
    } else {
        for (int it = 0; it < 100; ++it) {
            const double mid = 0.5 * (lo + hi);
            (meets(std::exp(mid)) ? lo : hi) = mid;
        }
    }
    double q = std::exp(lo);
    std::vector<std::size_t> starts = greedy_bin_starts(mass, q);
    if (static_cast<int>(starts.size()) > options.max_radius_bins) {
        // The cap binds: the smallest q whose greedy binning fits the cap.
        double qlo = std::log(q), qhi = 0.5 * std::log(mass.back() / mass.front()) + 1e-9;
        for (int it = 0; it < 100; ++it) {
            const double mid = 0.5 * (qlo + qhi);
            if (static_cast<int>(greedy_bin_starts(mass, std::exp(mid)).size()) > options.max_radius_bins)
                qlo = mid;
            else
                qhi = mid;
        }
        q = std::exp(qhi);
        starts = greedy_bin_starts(mass, q);
    }

    LiggghtsBinning out;
    out.tolerance_rel = options.tolerance_rel;
    out.mass_ratio_limit = q;
    const std::size_t nb = starts.size();
    std::vector<double> m_lo(nb), m_hi(nb);
    out.bead_bin.assign(n, 0);
    out.bins.resize(nb);
    for (std::size_t b = 0; b < nb; ++b) {
        const std::size_t s = starts[b], e = b + 1 < nb ? starts[b + 1] : n;
        m_lo[b] = mass[s];
        m_hi[b] = mass[e - 1];
        LiggghtsRadiusBin& bin = out.bins[b];
        bin.type = static_cast<int>(b) + 1;
        bin.r_min_um = scene.beads[order[s]].radius_um;
        bin.r_max_um = scene.beads[order[e - 1]].radius_um;
        bin.n_beads = static_cast<int>(e - s);
        for (std::size_t k = s; k < e; ++k) {
            out.bead_bin[order[k]] = static_cast<int>(b);
            if (frozen[order[k]]) ++bin.n_frozen;
        }
    }
    int next_type = static_cast<int>(nb) + 1;
    for (auto& bin : out.bins) {
        if (bin.n_frozen > 0) bin.frozen_type = next_type++;
    }
    out.wall_type = next_type;
    out.n_types = next_type;
    out.bead_type.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        const auto& bin = out.bins[out.bead_bin[i]];
        out.bead_type[i] = frozen[i] ? bin.frozen_type : bin.type;
    }

    // Each type: its bin and role.
    enum class Role { Free, Frozen, Wall };
    std::vector<std::pair<Role, std::size_t>> role(out.n_types + 1, {Role::Wall, 0});
    for (std::size_t b = 0; b < nb; ++b) {
        role[out.bins[b].type] = {Role::Free, b};
        if (out.bins[b].frozen_type) role[out.bins[b].frozen_type] = {Role::Frozen, b};
    }

    const double Ln = std::log(law.e_n), Lt = std::log(law.e_t);
    const double Kn = (kPi * kPi + Ln * Ln) / (law.t_n * law.t_n);
    const double Kt = (kPi * kPi + Lt * Lt) / (law.t_t * law.t_t);
    const double an = -Ln / law.t_n, at = -Lt / law.t_t;
    const int T = out.n_types;
    out.k_n.assign(static_cast<std::size_t>(T) * T, 0.0);
    out.k_t = out.gamma_n = out.gamma_t = out.k_n;
    double worst_q = 1.0;  // over pairs that occur
    for (int p = 1; p <= T; ++p) {
        for (int r = p; r <= T; ++r) {
            const auto [rp, bp] = role[p];
            const auto [rr, br] = role[r];
            double mmin, mmax;
            bool occurs = true;
            if (rp == Role::Free && rr == Role::Free) {
                mmin = effective_mass(m_lo[bp], m_lo[br]);
                mmax = effective_mass(m_hi[bp], m_hi[br]);
            } else if (rp == Role::Free || rr == Role::Free) {  // against a frozen bead or a wall: m_eff = m_free
                const std::size_t b = rp == Role::Free ? bp : br;
                mmin = m_lo[b];
                mmax = m_hi[b];
            } else {  // frozen-frozen, frozen-wall, wall-wall: no motion results; keep the values sane
                const std::size_t b = rp != Role::Wall ? bp : (rr != Role::Wall ? br : nb - 1);
                mmin = m_lo[b];
                mmax = m_hi[b];
                occurs = false;
            }
            const double md = std::sqrt(mmin * mmax);
            if (occurs) worst_q = std::max(worst_q, std::sqrt(mmax / mmin));
            const std::size_t i1 = static_cast<std::size_t>(p - 1) * T + (r - 1);
            const std::size_t i2 = static_cast<std::size_t>(r - 1) * T + (p - 1);
            out.k_n[i1] = out.k_n[i2] = md * Kn;
            out.k_t[i1] = out.k_t[i2] = 2.0 / 7.0 * md * Kt;
            out.gamma_n[i1] = out.gamma_n[i2] = 2.0 * an;
            out.gamma_t[i1] = out.gamma_t[i2] = 2.0 / 7.0 * 2.0 * at;
        }
    }
    const auto normal = worst_error({law.e_n, law.t_n, law.e_n, law.t_n}, worst_q);
    const auto tangential = worst_error({law.e_t, law.t_t, law.e_t, law.t_t}, worst_q);
    out.max_error_e_n = normal.restitution_rel;
    out.max_error_t_n = normal.contact_time_rel;
    out.max_error_e_t = tangential.restitution_rel;
    out.max_error_t_t = tangential.contact_time_rel;
    out.within_tolerance = std::max({out.max_error_e_n, out.max_error_t_n, out.max_error_e_t, out.max_error_t_t}) <=
                           options.tolerance_rel * (1.0 + 1e-9);
    return out;
}

}  // namespace tomodem
