// Splash blobs fitted beside a bead's edge (splash_blob_fit.hpp says why).
#include "splash_blob_fit.hpp"

#include <algorithm>
#include <cmath>

#include "core/rank_value.hpp"
#include "tomodem/eigen.hpp"
#include "tomodem/normal_cdf.hpp"

namespace tomodem {

double BlobFit::radius_at(double gray) const { return a > gray ? s * std::sqrt(2.0 * std::log(a / gray)) : 0.0; }

BlobFit blob_start(const SplashBlob& sb) {
    BlobFit b;
    for (int k = 0; k < 3; ++k) b.c[k] = sb.centre_um[k];
    b.a = sb.amplitude_gray, b.s = sb.sigma_um;
    b.origin = sb;
    return b;
}

std::vector<BlobFit> blobs_near(const std::vector<SplashBlob>& splashes, const double c[3], double R, double w) {
    std::vector<BlobFit> out;
    for (const SplashBlob& sb : splashes) {
        const BlobFit b = blob_start(sb);
        // Where it adds 2 gray, as the mask (splash_mask.cpp) paints it.
        const double reach = b.radius_at(2.0);
        if (reach <= 0) continue;
        const double d = std::hypot(b.c[0] - c[0], b.c[1] - c[1], b.c[2] - c[2]);
        if (std::abs(d - R) < w + reach) out.push_back(b);
    }
    return out;
}

double shell_share(const std::vector<BlobFit>& blobs, const double c[3], double R) {
    double share = 0;
    for (const BlobFit& b : blobs) {
        const double rho = b.radius_at(2.0);
        if (rho <= 0) continue;
        const double d = std::hypot(b.c[0] - c[0], b.c[1] - c[1], b.c[2] - c[2]);
        // The cap of the sphere of radius R within the ball of radius rho at
        // distance d: its area over the sphere's, (rho^2 - (d - R)^2) / (4 R d).
        if (d < 1e-9 * R) share += rho >= R ? 1.0 : 0.0;
        else share += std::clamp((rho * rho - (d - R) * (d - R)) / (4.0 * R * d), 0.0, 1.0);
    }
    return share;
}

__attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
void add_blob_values(const std::vector<BlobFit>& blobs, const double* x, const double* y, const double* z,
                     std::size_t n, double sign, double* out) {
    for (const BlobFit& b : blobs) {
        const double reach = b.reach_um(), k = -0.5 / (b.s * b.s), a = sign * b.a;
        if (reach <= 0) continue;
        const double r2 = reach * reach, cx = b.c[0], cy = b.c[1], cz = b.c[2];
#pragma omp simd
        for (std::size_t t = 0; t < n; ++t) {
            const double dx = x[t] - cx, dy = y[t] - cy, dz = z[t] - cz;
            const double d2 = dx * dx + dy * dy + dz * dz;
            out[t] += d2 < r2 ? a * exp_nonpositive(k * d2) : 0.0;
        }
    }
}

namespace {

// Residual r = e - sum_k a_k g_k of the q samples (x, y, z), and with J the
// Jacobian by parameter (column c at J + c q; five per blob: centre,
// amplitude, width). One loop per blob over the samples, so the exponentials
// vectorise.
__attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
void blob_residuals(const std::vector<BlobFit>& B, const double* x, const double* y, const double* z, const double* e,
                    std::size_t q, double* r, double* J) {
    for (std::size_t u = 0; u < q; ++u) r[u] = e[u];
    for (std::size_t k = 0; k < B.size(); ++k) {
        const double cx = B[k].c[0], cy = B[k].c[1], cz = B[k].c[2], a = B[k].a, is2 = 1.0 / (B[k].s * B[k].s);
        const double is = 1.0 / B[k].s;
        double* j = J ? J + 5 * k * q : nullptr;
        if (j) {
#pragma omp simd
            for (std::size_t u = 0; u < q; ++u) {
                const double dx = x[u] - cx, dy = y[u] - cy, dz = z[u] - cz;
                const double d2 = dx * dx + dy * dy + dz * dz;
                const double g = exp_nonpositive(-0.5 * d2 * is2), ag = a * g * is2;
                r[u] -= a * g;
                j[u] = -ag * dx, j[q + u] = -ag * dy, j[2 * q + u] = -ag * dz;
                j[3 * q + u] = -g, j[4 * q + u] = -ag * d2 * is;
            }
        } else {
#pragma omp simd
            for (std::size_t u = 0; u < q; ++u) {
                const double dx = x[u] - cx, dy = y[u] - cy, dz = z[u] - cz;
                r[u] -= a * exp_nonpositive(-0.5 * (dx * dx + dy * dy + dz * dz) * is2);
            }
        }
    }
}

__attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
double weighted_dot(const double* a, const double* b, const double* w, std::size_t q) {
    double s = 0;
#pragma omp simd reduction(+ : s)
    for (std::size_t u = 0; u < q; ++u) s += w[u] * a[u] * b[u];
    return s;
}

}  // namespace

std::vector<std::uint32_t> samples_near_blobs(const std::vector<BlobFit>& blobs, const double* x, const double* y,
                                              const double* z, std::size_t n) {
    std::vector<double> reach2;
    for (const BlobFit& b : blobs) reach2.push_back((b.reach_um() + b.s) * (b.reach_um() + b.s));
    std::vector<std::uint32_t> all;
    for (std::size_t t = 0; t < n; ++t)
        for (std::size_t k = 0; k < blobs.size(); ++k) {
            const BlobFit& b = blobs[k];
            const double dx = x[t] - b.c[0], dy = y[t] - b.c[1], dz = z[t] - b.c[2];
            if (dx * dx + dy * dy + dz * dz < reach2[k]) {
                all.push_back(static_cast<std::uint32_t>(t));
                break;
            }
        }
    const std::size_t stride = std::max<std::size_t>(1, all.size() / (1000 * std::max<std::size_t>(1, blobs.size())));
    std::size_t q = 0;
    for (std::size_t u = 0; u < all.size(); u += stride) all[q++] = all[u];
    all.resize(q);
    return all;
}

bool fit_blobs(std::vector<BlobFit>& blobs, const double* X, const double* Y, const double* Z, const double* E,
               std::size_t q, double voxel_um) {
    const std::size_t m = blobs.size();
    if (m == 0 || q < 30 * m) return false;
    const std::vector<BlobFit> start = blobs;
    const std::size_t np = 5 * m;
    std::vector<double> r(q), w(q, 1.0), J(np * q);
    auto cost = [&]() { return weighted_dot(r.data(), r.data(), w.data(), q); };
    Eigen::MatrixXd H(np, np);
    Eigen::VectorXd g(np);
    auto normal_equations = [&]() {
        for (std::size_t i = 0; i < np; ++i) {
            g(Eigen::Index(i)) = -weighted_dot(&J[i * q], r.data(), w.data(), q);
            for (std::size_t c = 0; c <= i; ++c)
                H(Eigen::Index(i), Eigen::Index(c)) = H(Eigen::Index(c), Eigen::Index(i)) =
                    weighted_dot(&J[i * q], &J[c * q], w.data(), q);
        }
    };
    // Huber weights with the robust scale of the start's residuals (1.4826
    // x their median absolute value, from at most 2048 of them).
    blob_residuals(blobs, X, Y, Z, E, q, r.data(), J.data());
    double scale = 1;
    {
        const std::size_t sub = (q + 2047) / 2048;
        std::vector<double> a;
        for (std::size_t u = 0; u < q; u += sub) a.push_back(std::abs(r[u]));
        scale = std::max(1e-9, 1.4826 * rank_value<16>(a.data(), a.size(), a.size() / 2));
        const double k = 2.0 * scale;
        for (std::size_t u = 0; u < q; ++u) w[u] = std::abs(r[u]) <= k ? 1.0 : k / std::abs(r[u]);
    }
    // A prior on each blob's centre (sd its starting width) and width (sd
    // half of it), in units of the residuals' scale: a blob the shell samples
    // only in part (its core inside the bead, beyond the shell) slid along
    // the edge and widened into the bead's own misfit, out of the bounds
    // below for a third of the blobs on `medium` and half at the paper's size.
    auto prior_cost = [&](const std::vector<BlobFit>& B) {
        double c = 0;
        for (std::size_t k = 0; k < m; ++k) {
            const SplashBlob& o = B[k].origin;
            for (int a = 0; a < 3; ++a) c += std::pow((B[k].c[a] - o.centre_um[a]) / o.sigma_um, 2);
            c += std::pow((B[k].s - o.sigma_um) / (0.5 * o.sigma_um), 2);
        }
        return scale * scale * c;
    };
    auto add_prior = [&]() {
        for (std::size_t k = 0; k < m; ++k) {
            const SplashBlob& o = blobs[k].origin;
            const double ic = scale * scale / (o.sigma_um * o.sigma_um), is = 4.0 * ic;
            const auto c = static_cast<Eigen::Index>(5 * k);
            for (int a = 0; a < 3; ++a) H(c + a, c + a) += ic, g(c + a) -= ic * (blobs[k].c[a] - o.centre_um[a]);
            H(c + 4, c + 4) += is, g(c + 4) -= is * (blobs[k].s - o.sigma_um);
        }
    };
    double c0 = cost() + prior_cost(blobs), lambda = 1e-3;
    normal_equations();
    add_prior();
    std::vector<double> r_trial(q);
    bool stepped = false;  // the fit took a step
    for (int it = 0; it < 12; ++it) {
        bool improved = false;
        double step = 0, gain = 0;
        for (int tries = 0; tries < 8 && !improved; ++tries) {
            Eigen::MatrixXd Hd = H;
            for (Eigen::Index c = 0; c < Eigen::Index(np); ++c) Hd(c, c) += lambda * std::max(H(c, c), 1e-12);
            const Eigen::VectorXd d = Hd.ldlt().solve(g);
            if (!d.allFinite()) break;
            std::vector<BlobFit> trial = blobs;
            bool valid = true;
            for (std::size_t k = 0; k < m; ++k) {
                const auto c = static_cast<Eigen::Index>(5 * k);
                for (int a = 0; a < 3; ++a) trial[k].c[a] += d(c + a);
                trial[k].a += d(c + 3), trial[k].s += d(c + 4);
                valid = valid && trial[k].a > 0 && trial[k].s > 0;
            }
            double c1 = 0;
            if (valid) {
                blob_residuals(trial, X, Y, Z, E, q, r_trial.data(), nullptr);
                c1 = weighted_dot(r_trial.data(), r_trial.data(), w.data(), q) + prior_cost(trial);
            }
            if (!valid || !(c1 < c0)) {
                lambda *= 4;
                continue;
            }
            gain = (c0 - c1) / c0;
            blobs = trial;
            lambda = std::max(1e-7, lambda / 3);
            improved = stepped = true;
            for (std::size_t k = 0; k < m; ++k) {
                const auto c = static_cast<Eigen::Index>(5 * k);
                step = std::max(step, std::sqrt(d(c) * d(c) + d(c + 1) * d(c + 1) + d(c + 2) * d(c + 2)));
            }
        }
        // Converged once the centres move by a twentieth of a voxel or the
        // cost by a ten-thousandth.
        if (!improved || step < 0.05 * voxel_um || gain < 1e-4) break;
        blob_residuals(blobs, X, Y, Z, E, q, r.data(), J.data());
        c0 = cost() + prior_cost(blobs);
        normal_equations();
        add_prior();
    }
    bool all = stepped;
    for (std::size_t k = 0; k < m; ++k) {
        const BlobFit& b = blobs[k];
        const SplashBlob& o = b.origin;
        const double moved = std::hypot(b.c[0] - o.centre_um[0], b.c[1] - o.centre_um[1], b.c[2] - o.centre_um[2]);
        const bool splash = b.a > o.amplitude_gray / 8 && b.a < 8 * o.amplitude_gray && b.s > voxel_um / 3 &&
                            b.s < 3.0 * o.sigma_um && moved < 2.0 * o.sigma_um + voxel_um;
        if (!splash) blobs[k] = start[k], all = false;
    }
    return all;
}

}  // namespace tomodem
