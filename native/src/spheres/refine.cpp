// Sub-voxel refinement of beads against the gray image; the model is in
// tomodem/spheres.hpp.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>

#include "tomodem/eigen.hpp"
#include "tomodem/spheres.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace tomodem {

namespace {

constexpr double kInvSqrt2Pi = 0.3989422804014327;

struct Fit {
    double c[3] = {0, 0, 0};
    double R = 0, s = 1, f = 0, bin = 1, bout = 0;
    double rms = 0;
    bool ok = false;
};

struct Sample {
    double x, y, z, v;  // position (um) and gray value
    double PN;          // sum over neighbours of their P_j (blurred glass fractions add)
    double FN;          // sum over neighbours of their fringe f_j F_j
};

struct Geometry {
    Dims dims;
    Spacing sp;
    std::size_t k_begin = 0, k_end = 0;  // slices available
};

inline double Phi(double u) { return 0.5 * std::erfc(-u / std::numbers::sqrt2); }

// P and its derivatives for the shell (terms in R + rho dropped), and the
// fringe basis F = -s^2 lap P = g(u) (s + R u) / rho (the phantom's and the
// transport-of-intensity phase-contrast fringe) with its derivatives.
struct Ball {
    double P, dR, drho, ds, F, dF_dR, dF_drho, dF_ds;
};
inline Ball ball(double rho, double R, double s) {
    Ball b;
    const double u = (R - rho) / s;
    const double g = kInvSqrt2Pi * std::exp(-0.5 * u * u);
    const double k = 1.0 + s * u / rho;
    b.P = Phi(u) - (s / rho) * g;
    b.dR = g * k / s;
    b.drho = -g * k / s + s * g / (rho * rho);
    b.ds = -g * k * u / s - g / rho;
    b.F = g * (s + R * u) / rho;
    const double Fu = g * (R - u * (s + R * u)) / rho;
    b.dF_dR = Fu / s + g * u / rho;
    b.dF_drho = -Fu / s - b.F / rho;
    b.dF_ds = -Fu * u / s + g / rho;
    return b;
}

// The gray value model of one sample for fit p.
inline double model(const Sample& q, const Fit& p, Ball* out_b = nullptr, double* out_rho = nullptr) {
    const double dx = q.x - p.c[0], dy = q.y - p.c[1], dz = q.z - p.c[2];
    const double rho = std::max(1e-9, std::sqrt(dx * dx + dy * dy + dz * dz));
    const Ball b = ball(rho, p.R, p.s);
    const double U = b.P + q.PN;
    if (out_b) *out_b = b;
    if (out_rho) *out_rho = rho;
    return p.bout + (p.bin - p.bout) * U + p.f * b.F + q.FN;
}

// Linear levels (b_in, b_out, f) for fixed geometry.
void solve_levels(const std::vector<Sample>& S, Fit& p, bool fringe) {
    Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
    Eigen::Vector3d r = Eigen::Vector3d::Zero();
    for (const Sample& q : S) {
        Ball b;
        double rho;
        Fit g = p;
        g.bin = 1, g.bout = 0, g.f = 0;
        model(q, g, &b, &rho);
        const double U = b.P + q.PN;
        const Eigen::Vector3d a(U, 1.0 - U, fringe ? b.F : 0.0);
        A += a * a.transpose();
        r += a * (q.v - q.FN);
    }
    if (!fringe) A(2, 2) = 1.0;
    const Eigen::Vector3d x = A.ldlt().solve(r);
    if (x.allFinite()) {
        p.bin = x(0);
        p.bout = x(1);
        p.f = fringe ? x(2) : 0.0;
    }
}

// Robust Levenberg-Marquardt on (cx, cy, cz, R, s, f, b_in, b_out).
// One model evaluation per sample for the Jacobian and one per trial step:
// the residuals of an accepted trial are kept, so the Huber weights and the
// cost of the next iteration need no further pass over the samples.
Fit levenberg_marquardt(const std::vector<Sample>& S, Fit p, bool fringe, int max_iter) {
    const int np = 8;
    std::vector<double> res(S.size()), trial(S.size()), w(S.size(), 1.0), a(S.size());
    auto residuals_into = [&](const Fit& f, std::vector<double>& out) {
        for (std::size_t t = 0; t < S.size(); ++t) out[t] = S[t].v - model(S[t], f);
    };
    auto weighted_cost = [&](const std::vector<double>& r) {
        double ss = 0;
        for (std::size_t t = 0; t < r.size(); ++t) ss += w[t] * r[t] * r[t];
        return ss;
    };
    auto update_weights = [&]() {
        for (std::size_t t = 0; t < res.size(); ++t) a[t] = std::abs(res[t]);
        std::nth_element(a.begin(), a.begin() + a.size() / 2, a.end());
        const double scale = std::max(1e-9, 1.4826 * a[a.size() / 2]);
        const double k = 2.0 * scale;  // Huber
        for (std::size_t t = 0; t < res.size(); ++t) w[t] = std::abs(res[t]) <= k ? 1.0 : k / std::abs(res[t]);
    };
    residuals_into(p, res);
    update_weights();
    double cost = weighted_cost(res);
    double lambda = 1e-3;
    for (int it = 0; it < max_iter; ++it) {
        Eigen::Matrix<double, 8, 8> H = Eigen::Matrix<double, 8, 8>::Zero();
        Eigen::Matrix<double, 8, 1> g = Eigen::Matrix<double, 8, 1>::Zero();
        const double A = p.bin - p.bout;
        for (std::size_t t = 0; t < S.size(); ++t) {
            const Sample& q = S[t];
            Ball b;
            double rho;
            model(q, p, &b, &rho);
            const double r = res[t];
            const double dm_drho = A * b.drho + p.f * b.dF_drho;
            const double e[3] = {(q.x - p.c[0]) / rho, (q.y - p.c[1]) / rho, (q.z - p.c[2]) / rho};
            const double U = b.P + q.PN;
            Eigen::Matrix<double, 8, 1> J;
            J << -dm_drho * e[0], -dm_drho * e[1], -dm_drho * e[2], A * b.dR + p.f * b.dF_dR,
                A * b.ds + p.f * b.dF_ds, fringe ? b.F : 0.0, U, 1.0 - U;
            H.selfadjointView<Eigen::Lower>().rankUpdate(J, w[t]);
            g += w[t] * r * J;
        }
        H = H.selfadjointView<Eigen::Lower>();
        if (!fringe) H(5, 5) = 1.0, g(5) = 0.0;
        bool improved = false, converged = false;
        for (int tries = 0; tries < 8 && !improved; ++tries) {
            Eigen::Matrix<double, 8, 8> Hd = H;
            for (int c = 0; c < np; ++c) Hd(c, c) += lambda * std::max(H(c, c), 1e-12);
            const Eigen::Matrix<double, 8, 1> dlt = Hd.ldlt().solve(g);
            if (!dlt.allFinite()) return p;
            Fit n = p;
            n.c[0] += dlt(0), n.c[1] += dlt(1), n.c[2] += dlt(2);
            n.R += dlt(3);
            n.s += dlt(4);
            n.f += dlt(5);
            n.bin += dlt(6);
            n.bout += dlt(7);
            if (!(n.R > 0) || !(n.s > 0)) {
                lambda *= 4;
                continue;
            }
            residuals_into(n, trial);
            const double nc = weighted_cost(trial);
            if (nc < cost) {
                const double step = std::sqrt(dlt(0) * dlt(0) + dlt(1) * dlt(1) + dlt(2) * dlt(2) + dlt(3) * dlt(3));
                p = n;
                res.swap(trial);
                lambda = std::max(1e-7, lambda / 3);
                improved = true;
                converged = step < 1e-4 * p.R;  // 1e-4 of the radius
            } else {
                lambda *= 4;
            }
        }
        if (!improved || converged) break;
        update_weights();
        cost = weighted_cost(res);
    }
    double ss = 0;
    for (double r : res) ss += r * r;
    p.rms = S.empty() ? 0 : std::sqrt(ss / double(S.size()));
    p.ok = true;
    return p;
}

// Collects the shell samples of bead b (fit p) through at(i, j, k).
template <class At>
std::vector<Sample> gather(const At& at, const Geometry& G, const Fit& p, double w, std::size_t max_samples,
                           const std::vector<const Fit*>& nbrs, const std::optional<Container>& cont, double wall_margin) {
    const Spacing& sp = G.sp;
    const double rin = std::max(0.0, p.R - w), rout = p.R + w;
    auto clampi = [](double v, std::size_t n) {
        return static_cast<std::ptrdiff_t>(std::clamp(v, 0.0, double(n) - 1.0));
    };
    const std::ptrdiff_t k0 = std::max<std::ptrdiff_t>(clampi(std::floor((p.c[2] - rout) / sp.z - 0.5), G.dims.nz), G.k_begin);
    const std::ptrdiff_t k1 = std::min<std::ptrdiff_t>(clampi(std::ceil((p.c[2] + rout) / sp.z - 0.5), G.dims.nz),
                                                       static_cast<std::ptrdiff_t>(G.k_end) - 1);
    const std::ptrdiff_t j0 = clampi(std::floor((p.c[1] - rout) / sp.y - 0.5), G.dims.ny);
    const std::ptrdiff_t j1 = clampi(std::ceil((p.c[1] + rout) / sp.y - 0.5), G.dims.ny);
    // Row intervals of the shell: x with rin <= rho <= rout.
    struct Run { std::ptrdiff_t j, k, a, b; };
    std::vector<Run> runs;
    std::size_t total = 0;
    for (std::ptrdiff_t k = k0; k <= k1; ++k)
        for (std::ptrdiff_t j = j0; j <= j1; ++j) {
            const double dy = (j + 0.5) * sp.y - p.c[1], dz = (k + 0.5) * sp.z - p.c[2];
            const double q = dy * dy + dz * dz;
            if (q > rout * rout) continue;
            const double ao = std::sqrt(rout * rout - q);
            const double ai = q < rin * rin ? std::sqrt(rin * rin - q) : -1.0;
            auto ix = [&](double x) { return x / sp.x - 0.5; };
            const std::ptrdiff_t lo = std::max<std::ptrdiff_t>(0, static_cast<std::ptrdiff_t>(std::ceil(ix(p.c[0] - ao))));
            const std::ptrdiff_t hi = std::min<std::ptrdiff_t>(G.dims.nx - 1, static_cast<std::ptrdiff_t>(std::floor(ix(p.c[0] + ao))));
            if (ai < 0) {
                if (hi >= lo) runs.push_back({j, k, lo, hi}), total += hi - lo + 1;
            } else {
                const std::ptrdiff_t il = std::min(hi, static_cast<std::ptrdiff_t>(std::floor(ix(p.c[0] - ai))));
                const std::ptrdiff_t ir = std::max(lo, static_cast<std::ptrdiff_t>(std::ceil(ix(p.c[0] + ai))));
                if (il >= lo) runs.push_back({j, k, lo, il}), total += il - lo + 1;
                if (hi >= ir) runs.push_back({j, k, ir, hi}), total += hi - ir + 1;
            }
        }
    const std::size_t stride = std::max<std::size_t>(1, (total + max_samples - 1) / max_samples);
    std::vector<Sample> S;
    S.reserve(total / stride + 1);
    std::size_t counter = 0;
    for (const Run& r : runs) {
        for (std::ptrdiff_t i = r.a; i <= r.b; ++i, ++counter) {
            if (counter % stride) continue;
            Sample q;
            q.x = (i + 0.5) * sp.x, q.y = (r.j + 0.5) * sp.y, q.z = (r.k + 0.5) * sp.z;
            if (cont) {
                const auto& a = cont->axis_point_um;
                const auto& u = cont->axis_dir;
                const double e[3] = {q.x - a[0], q.y - a[1], q.z - a[2]};
                const double t = e[0] * u[0] + e[1] * u[1] + e[2] * u[2];
                const double r2 = e[0] * e[0] + e[1] * e[1] + e[2] * e[2] - t * t;
                const double R = cont->radius_um - wall_margin;
                if (R <= 0 || r2 > R * R) continue;
            }
            q.v = at(static_cast<std::size_t>(i), static_cast<std::size_t>(r.j), static_cast<std::size_t>(r.k));
            q.PN = 0.0;
            q.FN = 0.0;
            for (const Fit* n : nbrs) {
                const double dx = q.x - n->c[0], dy = q.y - n->c[1], dz = q.z - n->c[2];
                const double rho = std::sqrt(dx * dx + dy * dy + dz * dz);
                if (rho > n->R + 6 * n->s || rho < 1e-9) continue;
                const Ball b = ball(rho, n->R, n->s);
                q.PN += b.P;
                q.FN += n->f * b.F;
            }
            S.push_back(q);
        }
    }
    return S;
}

struct Job {
    const RefineOptions* opt;
    Geometry G;
    double voxel;  // smallest voxel size
};

// One bead, one round: two shells, the second about the first fit.
template <class At>
Fit refine_one(const At& at, const Job& job, const Fit& start, const std::vector<const Fit*>& nbrs) {
    const RefineOptions& o = *job.opt;
    const double w0 = o.shell_um > 0 ? o.shell_um : 3.0 * job.voxel + 1.5 * std::max(job.voxel, o.detection_voxel_um);
    const double margin = o.wall_margin_um >= 0 ? o.wall_margin_um : 3.0 * job.voxel;
    // A start that is already a fit (a later round: only the neighbours'
    // model changed) needs no wide first shell and may stop after one pass.
    const bool refit = start.ok;
    Fit p = start;
    p.ok = false;
    double w = refit ? std::max(3.0 * job.voxel, 3.5 * p.s) : std::max(w0, 2.5 * p.s);
    // Shells re-centred on the last fit until it stops moving (a bad cut at
    // the detection scale can start the fit a voxel or more off).
    for (int pass = 0; pass < 4; ++pass) {
        const auto S = gather(at, job.G, p, w, o.max_samples, nbrs, o.container, margin);
        if (S.size() < 50) return start;
        if (pass == 0) solve_levels(S, p, o.fringe);
        const Fit before = p;
        p = levenberg_marquardt(S, p, o.fringe, 20);
        w = std::max(3.0 * job.voxel, 3.5 * p.s);
        const double moved = std::sqrt((p.c[0] - before.c[0]) * (p.c[0] - before.c[0]) +
                                       (p.c[1] - before.c[1]) * (p.c[1] - before.c[1]) +
                                       (p.c[2] - before.c[2]) * (p.c[2] - before.c[2])) +
                             std::abs(p.R - before.R);
        if ((pass >= 1 || refit) && moved < 0.05 * job.voxel) break;
    }
    // Plausibility: the edge must be glass over air and the fit near the start.
    const double shift = std::sqrt((p.c[0] - start.c[0]) * (p.c[0] - start.c[0]) +
                                   (p.c[1] - start.c[1]) * (p.c[1] - start.c[1]) +
                                   (p.c[2] - start.c[2]) * (p.c[2] - start.c[2]));
    const bool ok = p.ok && p.bin > p.bout && p.s > 0.15 * job.voxel && p.s < 0.5 * start.R &&
                    std::abs(p.R - start.R) < 0.35 * start.R + w0 && shift < 0.35 * start.R + w0;
    if (!ok) {
        Fit f = start;
        f.ok = false;
        return f;
    }
    return p;
}

template <class At>
void refine_round(const At& at, const Job& job, const std::vector<std::size_t>& which, const std::vector<Fit>& prev,
                  std::vector<Fit>& next, const std::vector<std::vector<std::size_t>>& nbr_of, int threads) {
    const auto n = static_cast<std::ptrdiff_t>(which.size());
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
    for (std::ptrdiff_t t = 0; t < n; ++t) {
        const std::size_t b = which[t];
        std::vector<const Fit*> nb;
        for (std::size_t j : nbr_of[b]) nb.push_back(&prev[j]);
        next[b] = refine_one(at, job, prev[b], nb);
    }
}

std::vector<std::vector<std::size_t>> neighbours(const BeadList& beads, double reach) {
    std::vector<std::size_t> order(beads.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
        return beads[a].centre_um[2] != beads[b].centre_um[2] ? beads[a].centre_um[2] < beads[b].centre_um[2] : a < b;
    });
    double rmax = 0;
    for (const Bead& b : beads) rmax = std::max(rmax, b.radius_um);
    std::vector<std::vector<std::size_t>> out(beads.size());
    for (std::size_t a = 0; a < order.size(); ++a) {
        const Bead& A = beads[order[a]];
        for (std::size_t c = a + 1; c < order.size(); ++c) {
            const Bead& B = beads[order[c]];
            if (B.centre_um[2] - A.centre_um[2] > A.radius_um + rmax + reach) break;
            const double d = std::hypot(A.centre_um[0] - B.centre_um[0], A.centre_um[1] - B.centre_um[1],
                                        A.centre_um[2] - B.centre_um[2]);
            if (d < A.radius_um + B.radius_um + reach) {
                out[order[a]].push_back(order[c]);
                out[order[c]].push_back(order[a]);
            }
        }
    }
    for (auto& v : out) std::sort(v.begin(), v.end());
    return out;
}

Fit start_of(const Bead& b, double sigma) {
    Fit f;
    f.c[0] = b.centre_um[0], f.c[1] = b.centre_um[1], f.c[2] = b.centre_um[2];
    f.R = b.radius_um;
    f.s = sigma;
    f.ok = false;  // not refined yet
    return f;
}

RefineReport finish(BeadList& beads, const std::vector<Fit>& start, const std::vector<Fit>& fits) {
    RefineReport rep;
    for (std::size_t b = 0; b < beads.size(); ++b) {
        const Fit& f = fits[b];
        if (!f.ok) {
            ++rep.failed;
            continue;
        }
        ++rep.refined;
        rep.mean_shift_um += std::hypot(f.c[0] - start[b].c[0], f.c[1] - start[b].c[1], f.c[2] - start[b].c[2]);
        rep.mean_dr_um += f.R - start[b].R;
        rep.mean_sigma_um += f.s;
        rep.mean_fringe += f.f / (f.bin - f.bout);
        rep.mean_contrast += f.bin - f.bout;
        beads[b].centre_um = {f.c[0], f.c[1], f.c[2]};
        beads[b].radius_um = f.R;
        beads[b].quality = 1.0 / (1.0 + f.rms / (f.bin - f.bout));
    }
    if (rep.refined) {
        const double n = double(rep.refined);
        rep.mean_shift_um /= n, rep.mean_dr_um /= n, rep.mean_sigma_um /= n, rep.mean_fringe /= n, rep.mean_contrast /= n;
    }
    return rep;
}

void check_beads(const BeadList& beads) {
    for (const Bead& b : beads) {
        if (!(b.radius_um > 0) || !std::isfinite(b.radius_um) || !std::isfinite(b.centre_um[0]) ||
            !std::isfinite(b.centre_um[1]) || !std::isfinite(b.centre_um[2]))
            throw InvalidInput("refine: bead " + std::to_string(b.id) + " has a non-finite centre or a non-positive radius");
    }
}

}  // namespace

double blurred_ball(double rho, double R, double s) {
    if (rho < 1e-9 * std::max(1.0, R)) return std::erf(R / (s * std::numbers::sqrt2)) - 2 * R * kInvSqrt2Pi / s * std::exp(-0.5 * R * R / (s * s));
    const double u = (R - rho) / s, v = (R + rho) / s;
    return Phi(u) - Phi(-v) - s / rho * kInvSqrt2Pi * (std::exp(-0.5 * u * u) - std::exp(-0.5 * v * v));
}

template <class T>
RefineReport refine_beads(const Volume<T>& gray, BeadList& beads, const RefineOptions& opt, const Progress& progress) {
    check_beads(beads);
    if (gray.size() == 0) throw InvalidInput("refine: the gray image is empty");
    Job job{&opt, {gray.dims(), gray.spacing(), 0, gray.nz()}, std::min({gray.spacing().x, gray.spacing().y, gray.spacing().z})};
    const double sigma0 = opt.initial_sigma_um > 0 ? opt.initial_sigma_um : job.voxel;
    std::vector<Fit> start(beads.size()), cur;
    for (std::size_t b = 0; b < beads.size(); ++b) start[b] = start_of(beads[b], sigma0);
    cur = start;
    const auto nbr = neighbours(beads, 8.0 * job.voxel + 2 * opt.detection_voxel_um);
    std::vector<std::size_t> all(beads.size());
    std::iota(all.begin(), all.end(), std::size_t{0});
    auto at = [&gray](std::size_t i, std::size_t j, std::size_t k) { return static_cast<double>(gray(i, j, k)); };
    const int threads = opt.threads > 0 ? opt.threads : 0;
    for (int r = 0; r < std::max(1, opt.rounds); ++r) {
        std::vector<Fit> next(beads.size());
        if (threads > 0) refine_round(at, job, all, cur, next, nbr, threads);
        else {
#ifdef _OPENMP
            refine_round(at, job, all, cur, next, nbr, omp_get_max_threads());
#else
            refine_round(at, job, all, cur, next, nbr, 1);
#endif
        }
        // A failed fit keeps its previous values for the neighbours' model.
        for (std::size_t b = 0; b < beads.size(); ++b)
            if (!next[b].ok) next[b] = cur[b];
        cur = std::move(next);
        progress.report(double(r + 1) / std::max(1, opt.rounds));
    }
    return finish(beads, start, cur);
}

template RefineReport refine_beads(const Volume<uint8_t>&, BeadList&, const RefineOptions&, const Progress&);
template RefineReport refine_beads(const Volume<uint16_t>&, BeadList&, const RefineOptions&, const Progress&);
template RefineReport refine_beads(const Volume<float>&, BeadList&, const RefineOptions&, const Progress&);

RefineReport refine_beads_from_tiff(const std::string& path, const Spacing& spacing, BeadList& beads,
                                    const RefineOptions& opt, const Progress& progress) {
    check_beads(beads);
    TiffSlabReader reader(path);
    const Dims dims = reader.info().dims;
    Job job{&opt, {dims, spacing, 0, 0}, std::min({spacing.x, spacing.y, spacing.z})};
    const double sigma0 = opt.initial_sigma_um > 0 ? opt.initial_sigma_um : job.voxel;
    std::vector<Fit> start(beads.size()), cur;
    for (std::size_t b = 0; b < beads.size(); ++b) start[b] = start_of(beads[b], sigma0);
    cur = start;
    const auto nbr = neighbours(beads, 8.0 * job.voxel + 2 * opt.detection_voxel_um);
    const double w0 = opt.shell_um > 0 ? opt.shell_um : 3.0 * job.voxel + 1.5 * std::max(job.voxel, opt.detection_voxel_um);
    // Slices each bead needs (its largest shell, with room for the fit to move).
    auto span_of = [&](const Fit& f) {
        const double reach = f.R * 1.35 + 2 * w0 + 4 * job.voxel;
        const auto lo = static_cast<std::ptrdiff_t>(std::floor((f.c[2] - reach) / spacing.z));
        const auto hi = static_cast<std::ptrdiff_t>(std::ceil((f.c[2] + reach) / spacing.z));
        return std::pair<std::size_t, std::size_t>(std::clamp<std::ptrdiff_t>(lo, 0, dims.nz - 1),
                                                   std::clamp<std::ptrdiff_t>(hi, 0, dims.nz - 1));
    };
    std::size_t need = 1;
    for (const Fit& f : start) {
        const auto [lo, hi] = span_of(f);
        need = std::max(need, hi - lo + 1);
    }
    const double slice_mb = double(dims.slice()) * 4.0 / 1048576.0;
    const std::size_t H = std::min<std::size_t>(dims.nz, std::max<std::size_t>(need + 16, static_cast<std::size_t>(opt.slab_memory_mb / slice_mb)));
    std::vector<float> ring(H * dims.slice());
    std::vector<std::ptrdiff_t> slot_slice(H, -1);
    RefineReport rep;
    const int threads = opt.threads > 0 ? opt.threads :
#ifdef _OPENMP
                                        omp_get_max_threads();
#else
                                        1;
#endif
    auto at = [&](std::size_t i, std::size_t j, std::size_t k) {
        return static_cast<double>(ring[(k % H) * dims.slice() + j * dims.nx + i]);
    };
    const int rounds = std::max(1, opt.rounds);
    for (int r = 0; r < rounds; ++r) {
        std::vector<std::size_t> order(beads.size());
        std::iota(order.begin(), order.end(), std::size_t{0});
        std::vector<std::pair<std::size_t, std::size_t>> spans(beads.size());
        for (std::size_t b = 0; b < beads.size(); ++b) spans[b] = span_of(cur[b]);
        std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
            return spans[a].first != spans[b].first ? spans[a].first < spans[b].first : a < b;
        });
        std::vector<Fit> next(beads.size());
        std::size_t pos = 0;
        while (pos < order.size()) {
            const std::size_t k0 = spans[order[pos]].first;
            const std::size_t k1 = std::min(dims.nz, k0 + H);
            std::vector<std::size_t> batch;
            while (pos < order.size() && spans[order[pos]].second < k1) batch.push_back(order[pos++]);
            if (batch.empty()) batch.push_back(order[pos++]);  // cannot happen: H covers every span
            // Load the slices of [k0, k1) not yet in the ring, in chunks.
            for (std::size_t k = k0; k < k1;) {
                if (slot_slice[k % H] == static_cast<std::ptrdiff_t>(k)) {
                    ++k;
                    continue;
                }
                std::size_t e = k;
                while (e < k1 && e - k < 32 && slot_slice[e % H] != static_cast<std::ptrdiff_t>(e)) ++e;
                const auto slab = reader.read_slab<float>(k, e - k);
                for (std::size_t q = k; q < e; ++q) {
                    std::copy(slab.slice(q - k), slab.slice(q - k) + dims.slice(), ring.begin() + (q % H) * dims.slice());
                    slot_slice[q % H] = static_cast<std::ptrdiff_t>(q);
                }
                ++rep.slabs_read;
                k = e;
            }
            job.G.k_begin = k0;
            job.G.k_end = k1;
            refine_round(at, job, batch, cur, next, nbr, threads);
            progress.report((r + double(pos) / double(order.size())) / rounds);
        }
        for (std::size_t b = 0; b < beads.size(); ++b)
            if (!next[b].ok) next[b] = cur[b];
        cur = std::move(next);
    }
    const std::size_t slabs = rep.slabs_read;
    rep = finish(beads, start, cur);
    rep.slabs_read = slabs;
    return rep;
}

}  // namespace tomodem
