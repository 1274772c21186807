// Sub-voxel refinement of beads against the gray image; the model is in
// tomodem/spheres.hpp.
#include <algorithm>
#include <exception>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <numbers>
#include <numeric>

#include "core/rank_value.hpp"
#include "splash_blob_fit.hpp"
#include "wall_cut.hpp"
#include "tomodem/container_fit.hpp"
#include "tomodem/eigen.hpp"
#include "tomodem/normal_cdf.hpp"
#include "tomodem/preprocess.hpp"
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
    bool coarse = false;  // a fit of the coarse round (RefineOptions::coarse), not refined at full resolution yet
    bool beside_splashes = false;  // fitted beside splash blobs (RefineOptions::splashes)
};

// A shell's samples, one array per field (the model loop vectorises over them).
struct Shell {
    std::vector<double> x, y, z, v;  // position (um) and gray value
    std::vector<double> PN;          // sum over neighbours of their P_j (blurred glass fractions add)
    std::vector<double> FN;          // sum over neighbours of their fringe f_j F_j
    // The samples come by image rows (k, then j, then i): row r holds the
    // samples [row_begin[r], row_begin[r + 1]), at y row_y[r] and z row_z[r],
    // so a neighbour visits only the rows its reach crosses.
    std::vector<std::uint32_t> row_begin;
    std::vector<double> row_y, row_z;
    std::size_t size() const { return x.size(); }
    bool empty() const { return x.empty(); }
    void reserve(std::size_t n) {
        for (auto* a : {&x, &y, &z, &v, &PN, &FN}) a->reserve(n);
    }
    // Closes the row of the samples added since the last call (an empty row is dropped).
    void end_row(double y_row, double z_row) {
        if (row_begin.empty()) row_begin.push_back(0);
        if (x.size() == row_begin.back()) return;
        row_begin.push_back(static_cast<std::uint32_t>(x.size()));
        row_y.push_back(y_row), row_z.push_back(z_row);
    }
    // A sample with no neighbour model yet (add_neighbours adds it).
    void add(double xs, double ys, double zs, double value) {
        x.push_back(xs), y.push_back(ys), z.push_back(zs), v.push_back(value), PN.push_back(0.0), FN.push_back(0.0);
    }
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
inline Ball ball(double rho, double ir, double R, double s, double is) {
    Ball b;
    const double u = (R - rho) * is;
    const PhiG pg = phi_g_fast(u);
    const double g = pg.g;
    const double gir = g * ir;
    const double gk_s = g * is + u * gir;  // g k / s, k = 1 + s u / rho
    b.P = pg.Phi - s * gir;
    b.dR = gk_s;
    b.drho = -gk_s + s * gir * ir;
    b.ds = -gk_s * u - gir;
    const double su = s + R * u;
    b.F = gir * su;
    const double Fu = gir * (R - u * su);
    b.dF_dR = Fu * is + u * gir;
    b.dF_drho = -Fu * is - b.F * ir;
    b.dF_ds = -Fu * u * is + gir;
    return b;
}
// P and F only (the neighbours' model).
inline void ball_PF(double rho, double R, double s, double& P, double& F) {
    const double ir = 1.0 / rho;
    const double u = (R - rho) / s;
    const PhiG pg = phi_g_fast(u);
    const double gir = pg.g * ir;
    P = pg.Phi - s * gir;
    F = gir * (s + R * u);
}

// The sample loops below carry three clones, picked at load time by the CPU:
// AVX-512 (x86-64-v4, eight doubles a vector), AVX2 (v3) and the baseline.
// The AVX-512 clone took the refinement of `medium` from 1.19 to 0.91 s
// (K = 1) and 1.35 to 1.05 s (K = 2), the paper's size 13.6 to 11.4 s, with
// the same accuracy to the third digit; the vector width orders the sums,
// so the last bits of a fit depend on the CPU (never on the thread count).

// Linear levels (b_in, b_out, f) for fixed geometry.
__attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
void solve_levels(const Shell& S, Fit& p, bool fringe) {
    double s00 = 0, s01 = 0, s02 = 0, s11 = 0, s12 = 0, s22 = 0, r0 = 0, r1 = 0, r2 = 0;
    const double cx = p.c[0], cy = p.c[1], cz = p.c[2], R = p.R, s = p.s;
    const double fringe_on = fringe ? 1.0 : 0.0;
    const double *X = S.x.data(), *Y = S.y.data(), *Z = S.z.data(), *V = S.v.data(), *PN = S.PN.data(), *FN = S.FN.data();
    const std::size_t n = S.size();
#pragma omp simd reduction(+ : s00, s01, s02, s11, s12, s22, r0, r1, r2)
    for (std::size_t t = 0; t < n; ++t) {
        const double dx = X[t] - cx, dy = Y[t] - cy, dz = Z[t] - cz;
        const double rho = std::max(1e-9, std::sqrt(dx * dx + dy * dy + dz * dz));
        double P, F;
        ball_PF(rho, R, s, P, F);
        const double a0 = P + PN[t], a1 = 1.0 - a0, a2 = fringe_on * F, v = V[t] - FN[t];
        s00 += a0 * a0, s01 += a0 * a1, s02 += a0 * a2, s11 += a1 * a1, s12 += a1 * a2, s22 += a2 * a2;
        r0 += a0 * v, r1 += a1 * v, r2 += a2 * v;
    }
    Eigen::Matrix3d A;
    A << s00, s01, s02, s01, s11, s12, s02, s12, s22;
    const Eigen::Vector3d r(r0, r1, r2);
    if (!fringe) A(2, 2) = 1.0;
    const Eigen::Vector3d x = A.ldlt().solve(r);
    if (x.allFinite()) {
        p.bin = x(0);
        p.bout = x(1);
        p.f = fringe ? x(2) : 0.0;
    }
}

// The Jacobian is kept in single precision: rounded to a float, an entry
// moves H and g by a relative 6e-8, and the fixed point of the fit, where
// g = 0, by about 1e-4 um (a thousandth of the paper-size centre error); the
// normal equations' products then run twice as many to a vector.
using JacobianValue = float;

// Residuals r and Jacobian J (by parameter: column r at J + r n) of fit f.
__attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
void evaluate_model(const Shell& S, const Fit& f, bool fringe, double* r, JacobianValue* J) {
    const double A = f.bin - f.bout;
    const double fr = f.f, is = 1.0 / f.s, R = f.R, s = f.s, bout = f.bout;
    const double cx = f.c[0], cy = f.c[1], cz = f.c[2];
    const double fringe_on = fringe ? 1.0 : 0.0;  // a select on the bool does not vectorise
    const std::size_t n = S.size();
    const double *X = S.x.data(), *Y = S.y.data(), *Z = S.z.data(), *V = S.v.data(), *PN = S.PN.data(), *FN = S.FN.data();
#pragma omp simd
    for (std::size_t t = 0; t < n; ++t) {
        const double dx = X[t] - cx, dy = Y[t] - cy, dz = Z[t] - cz;
        const double rho = std::max(1e-9, std::sqrt(dx * dx + dy * dy + dz * dz));
        const double ir = 1.0 / rho;
        const Ball b = ball(rho, ir, R, s, is);
        const double U = b.P + PN[t];
        r[t] = V[t] - (bout + A * U + fr * b.F + FN[t]);
        const double dm = (A * b.drho + fr * b.dF_drho) * ir;
        JacobianValue* j = &J[t];  // by parameter: parameter r at j[r * n]
        j[0] = static_cast<JacobianValue>(-dm * dx), j[n] = static_cast<JacobianValue>(-dm * dy);
        j[2 * n] = static_cast<JacobianValue>(-dm * dz);
        j[3 * n] = static_cast<JacobianValue>(A * b.dR + fr * b.dF_dR);
        j[4 * n] = static_cast<JacobianValue>(A * b.ds + fr * b.dF_ds);
        j[5 * n] = static_cast<JacobianValue>(fringe_on * b.F);
        j[6 * n] = static_cast<JacobianValue>(U);
        j[7 * n] = static_cast<JacobianValue>(1.0 - U);
    }
}

// The 2 x 4 dot products of rows a0, a1 with b0..b3 over m samples, added to
// out: eight independent sums, so the FMAs do not wait on one another (over
// one block of the normal equations, at most 256 samples, in the Jacobian's
// precision; the blocks add up in double).
inline void dots_2x4(const JacobianValue* a0, const JacobianValue* a1, const JacobianValue* const b[4], std::size_t m,
                     double out[2][4]) {
    JacobianValue s00 = 0, s01 = 0, s02 = 0, s03 = 0, s10 = 0, s11 = 0, s12 = 0, s13 = 0;
    const JacobianValue *b0 = b[0], *b1 = b[1], *b2 = b[2], *b3 = b[3];
#pragma omp simd reduction(+ : s00, s01, s02, s03, s10, s11, s12, s13)
    for (std::size_t t = 0; t < m; ++t) {
        s00 += a0[t] * b0[t], s01 += a0[t] * b1[t], s02 += a0[t] * b2[t], s03 += a0[t] * b3[t];
        s10 += a1[t] * b0[t], s11 += a1[t] * b1[t], s12 += a1[t] * b2[t], s13 += a1[t] * b3[t];
    }
    out[0][0] += s00, out[0][1] += s01, out[0][2] += s02, out[0][3] += s03;
    out[1][0] += s10, out[1][1] += s11, out[1][2] += s12, out[1][3] += s13;
}

// Normal equations H = J^T W J (lower triangle) and g = J^T W r of the
// Jacobian J by parameter (column r at J + r n), over blocks of samples that
// stay in the first-level cache (36 passes over the whole of a J larger than
// the cache cost as much as the model itself).
__attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
void normal_equations(const JacobianValue* J, const double* w, const double* res, std::size_t n, double h[8][8],
                      double g[8]) {
    constexpr int np = 8;
    constexpr std::size_t kBlock = 256;
    double H[np][np] = {}, G[np] = {};
    alignas(64) JacobianValue WJ[np][kBlock];
    for (std::size_t t0 = 0; t0 < n; t0 += kBlock) {
        const std::size_t m = std::min(kBlock, n - t0);
        for (int r = 0; r < np; ++r) {
            const JacobianValue* jr = J + r * n + t0;
#pragma omp simd
            for (std::size_t t = 0; t < m; ++t) WJ[r][t] = static_cast<JacobianValue>(w[t0 + t]) * jr[t];
        }
        const JacobianValue* lo[4] = {J + 0 * n + t0, J + 1 * n + t0, J + 2 * n + t0, J + 3 * n + t0};
        const JacobianValue* hi[4] = {J + 4 * n + t0, J + 5 * n + t0, J + 6 * n + t0, J + 7 * n + t0};
        for (int r = 0; r < np; r += 2) {
            double out[2][4] = {};
            dots_2x4(WJ[r], WJ[r + 1], lo, m, out);  // columns 0..3
            for (int c = 0; c < 4; ++c) H[r][c] += out[0][c], H[r + 1][c] += out[1][c];
            if (r >= 4) {
                double o2[2][4] = {};
                dots_2x4(WJ[r], WJ[r + 1], hi, m, o2);  // columns 4..7
                for (int c = 0; c < 4; ++c) H[r][4 + c] += o2[0][c], H[r + 1][4 + c] += o2[1][c];
            }
        }
        double g0 = 0, g1 = 0, g2 = 0, g3 = 0, g4 = 0, g5 = 0, g6 = 0, g7 = 0;
        const double* rb = res + t0;
#pragma omp simd reduction(+ : g0, g1, g2, g3, g4, g5, g6, g7)
        for (std::size_t t = 0; t < m; ++t) {
            g0 += WJ[0][t] * rb[t], g1 += WJ[1][t] * rb[t], g2 += WJ[2][t] * rb[t], g3 += WJ[3][t] * rb[t];
            g4 += WJ[4][t] * rb[t], g5 += WJ[5][t] * rb[t], g6 += WJ[6][t] * rb[t], g7 += WJ[7][t] * rb[t];
        }
        G[0] += g0, G[1] += g1, G[2] += g2, G[3] += g3, G[4] += g4, G[5] += g5, G[6] += g6, G[7] += g7;
    }
    for (int r = 0; r < np; ++r) {
        g[r] = G[r];
        for (int c = 0; c <= r; ++c) h[r][c] = H[r][c];
    }
}

// Robust Levenberg-Marquardt on (cx, cy, cz, R, s, f, b_in, b_out).
// One model evaluation per sample and trial step: it yields the residual
// and the Jacobian row, both kept when the step is accepted, so the Huber
// weights, the cost and the normal equations of the next iteration need
// no further model evaluation.
__attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
Fit levenberg_marquardt(const Shell& S, Fit p, bool fringe, int max_iter, double step_tol_um, bool hold_blur = false) {
    constexpr int np = 8;
    const std::size_t n = S.size();
    // Residuals of p and of the trial, Huber weights (update_weights sets them
    // before any use), residual magnitudes and the Jacobians of p and of the
    // trial by parameter: per-thread scratch kept between calls, every entry
    // written before it is read (fresh vectors were zeroed for every call:
    // 1.3 MB a call at the paper's 40,000 samples per shell).
    thread_local std::vector<double> res, trial, w, a;
    thread_local std::vector<JacobianValue> J, Jt;
    res.resize(n), trial.resize(n), w.resize(n), a.resize(n);
    J.resize(n * np), Jt.resize(n * np);
    auto evaluate = [&](const Fit& f, std::vector<double>& r_out, std::vector<JacobianValue>& J_out) {
        evaluate_model(S, f, fringe, r_out.data(), J_out.data());
    };
    auto weighted_cost = [&](const std::vector<double>& r) {
        double ss = 0;
        const double *pr = r.data(), *pw = w.data();
#pragma omp simd reduction(+ : ss)
        for (std::size_t t = 0; t < r.size(); ++t) ss += pw[t] * pr[t] * pr[t];
        return ss;
    };
    auto update_weights = [&]() {
        // The robust scale (1.4826 x the median absolute residual) from at
        // most 4096 of the residuals, evenly spread: its relative error, about
        // 2 %, moves the Huber corner no more than the noise does, and the
        // selection over every residual cost as much as the model.
        const std::size_t stride = (res.size() + 4095) / 4096;
        std::size_t m = 0;
        for (std::size_t t = 0; t < res.size(); t += stride) a[m++] = std::abs(res[t]);
        const double scale = std::max(1e-9, 1.4826 * rank_value_linear(a.data(), m, m / 2));
        const double k = 2.0 * scale;  // Huber
        const double* pr = res.data();
        double* pw = w.data();
#pragma omp simd
        for (std::size_t t = 0; t < res.size(); ++t) pw[t] = std::abs(pr[t]) <= k ? 1.0 : k / std::abs(pr[t]);
    };
    evaluate(p, res, J);
    update_weights();
    double cost = weighted_cost(res);
    double lambda = 1e-3;
    for (int it = 0; it < max_iter; ++it) {
        double h[np][np], gs[np];
        normal_equations(J.data(), w.data(), res.data(), n, h, gs);
        Eigen::Matrix<double, 8, 8> H;
        Eigen::Matrix<double, 8, 1> g;
        for (int r = 0; r < np; ++r) {
            g(r) = gs[r];
            for (int c = 0; c <= r; ++c) H(r, c) = H(c, r) = h[r][c];
        }
        if (!fringe) H(5, 5) = 1.0, g(5) = 0.0;
        if (hold_blur) {
            for (int c = 0; c < np; ++c) H(4, c) = H(c, 4) = 0.0;
            H(4, 4) = 1.0, g(4) = 0.0;
        }
        bool improved = false, converged = false;
        for (int tries = 0; tries < 8 && !improved; ++tries) {
            Eigen::Matrix<double, 8, 8> Hd = H;
            for (int c = 0; c < np; ++c) Hd(c, c) += lambda * std::max(H(c, c), 1e-12);
            const Eigen::Matrix<double, 8, 1> dlt = Hd.ldlt().solve(g);
            if (!dlt.allFinite()) return p;
            Fit nf = p;
            nf.c[0] += dlt(0), nf.c[1] += dlt(1), nf.c[2] += dlt(2);
            nf.R += dlt(3);
            nf.s += dlt(4);
            nf.f += dlt(5);
            nf.bin += dlt(6);
            nf.bout += dlt(7);
            if (!(nf.R > 0) || !(nf.s > 0)) {
                lambda *= 4;
                continue;
            }
            evaluate(nf, trial, Jt);
            const double nc = weighted_cost(trial);
            if (nc < cost) {
                const double step = std::sqrt(dlt(0) * dlt(0) + dlt(1) * dlt(1) + dlt(2) * dlt(2) + dlt(3) * dlt(3));
                p = nf;
                res.swap(trial);
                J.swap(Jt);
                lambda = std::max(1e-7, lambda / 3);
                improved = true;
                converged = step < std::max(step_tol_um, 1e-4 * p.R);  // 1e-4 of the radius at least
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

// The gray value the bead's model leaves at samples idx of S (the
// neighbours' included), in order.
__attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
void residuals_at(const Shell& S, const Fit& f, bool fringe, const std::vector<std::uint32_t>& idx, double* out) {
    const double A = f.bin - f.bout, fr = fringe ? f.f : 0.0;
    const double *X = S.x.data(), *Y = S.y.data(), *Z = S.z.data(), *V = S.v.data(), *PN = S.PN.data(), *FN = S.FN.data();
    const std::uint32_t* I = idx.data();
    const std::size_t q = idx.size();
#pragma omp simd
    for (std::size_t u = 0; u < q; ++u) {
        const std::uint32_t t = I[u];
        const double dx = X[t] - f.c[0], dy = Y[t] - f.c[1], dz = Z[t] - f.c[2];
        double P, F;
        ball_PF(std::max(1e-9, std::sqrt(dx * dx + dy * dy + dz * dz)), f.R, f.s, P, F);
        out[u] = V[t] - (f.bout + A * (P + PN[t]) + fr * F + FN[t]);
    }
}

// Adds the neighbours' blurred glass fractions P and fringes f F to the
// samples (each within its reach R + 4.5 s, where P is within 4e-6 of 0 and
// F within 1e-4 of it, under a hundredth of a gray). 6 s before visited a
// fifth more samples for the same fits: `medium` at 1/2 refinement 0.72 ->
// 0.70 s, centre RMS to the third digit on `medium` and `small`, and the
// paper size's spheres 0.0645 -> 0.0643 um; at 4 s 0.68 s but the paper
// size's spheres 0.0658 um. Each neighbour visits only the
// shell's rows its reach crosses (rows in slice order: a binary search finds
// the slices); those within reach are listed first, so the model runs
// (vectorised) on them alone.
__attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
void add_neighbours(Shell& S, const std::vector<const Fit*>& nbrs) {
    thread_local std::vector<std::uint32_t> idx;
    thread_local std::vector<double> d2s, P, F;  // squared distances of the listed samples, their P and F
    for (const Fit* nb : nbrs) {
        const double reach = nb->R + 4.5 * nb->s;
        const double cx = nb->c[0], cy = nb->c[1], cz = nb->c[2], R = nb->R, s = nb->s, f = nb->f;
        const auto r0 = std::lower_bound(S.row_z.begin(), S.row_z.end(), cz - reach) - S.row_z.begin();
        const auto r1 = std::upper_bound(S.row_z.begin(), S.row_z.end(), cz + reach) - S.row_z.begin();
        std::size_t m = 0;
        for (auto r = static_cast<std::size_t>(r0); r < static_cast<std::size_t>(r1); ++r) {
            const double dy = S.row_y[r] - cy, dz = S.row_z[r] - cz;
            if (dy * dy + dz * dz > reach * reach) continue;  // no sample of the row within reach
            const std::uint32_t t0 = S.row_begin[r], t1 = S.row_begin[r + 1];
            if (idx.size() < m + (t1 - t0)) idx.resize(2 * (m + (t1 - t0))), d2s.resize(idx.size());
            for (std::uint32_t t = t0; t < t1; ++t) {
                const double ex = S.x[t] - cx, ey = S.y[t] - cy, ez = S.z[t] - cz;
                const double d2 = ex * ex + ey * ey + ez * ez;
                idx[m] = t, d2s[m] = d2;
                m += d2 <= reach * reach && d2 >= 1e-18;
            }
        }
        P.resize(m), F.resize(m);
        double *pd = d2s.data(), *pP = P.data(), *pF = F.data();
#pragma omp simd
        for (std::size_t q = 0; q < m; ++q) ball_PF(std::sqrt(pd[q]), R, s, pP[q], pF[q]);
        for (std::size_t q = 0; q < m; ++q) S.PN[idx[q]] += pP[q], S.FN[idx[q]] += f * pF[q];
    }
}

// The row of the excluded mask that shell row (y, z) um reads: on the
// image's own grid by index (the voxel holding a voxel centre is that voxel),
// on another grid by position (the mask voxel holding the point; outside the
// mask: not excluded). The row is found once per shell row, not per sample.
struct MaskRow {
    const std::uint8_t* row = nullptr;  // null: nothing excluded on this row
    std::size_t nx = 0;
    double sx = 1;
    bool by_index = false;
    MaskRow(const Volume<uint8_t>* m, bool on_grid, std::ptrdiff_t j, std::ptrdiff_t k, double y, double z) {
        if (!m) return;
        by_index = on_grid;
        nx = m->nx(), sx = m->spacing().x;
        if (on_grid) {
            row = &(*m)(0, static_cast<std::size_t>(j), static_cast<std::size_t>(k));
            return;
        }
        const double fj = std::floor(y / m->spacing().y), fk = std::floor(z / m->spacing().z);
        if (fj < 0 || fk < 0 || fj >= double(m->ny()) || fk >= double(m->nz())) return;
        row = &(*m)(0, std::size_t(fj), std::size_t(fk));
    }
    bool excluded(std::ptrdiff_t i, double x) const {
        if (!row) return false;
        if (by_index) return row[i] != 0;
        const double q = x / sx;  // floor(q) is q's truncation for q >= 0
        return q >= 0 && q < double(nx) && row[static_cast<std::size_t>(q)] != 0;
    }
};

// Collects the shell samples of bead b (fit p) through at(i, j, k).
template <class At>
Shell gather(const At& at, const Geometry& G, const Fit& p, double w, std::size_t max_samples, std::size_t min_stride,
                           const std::vector<const Fit*>& nbrs, const WallCut* wall,
                           const Volume<uint8_t>* excluded, std::size_t* n_excluded = nullptr) {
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
    const std::size_t stride = std::max<std::size_t>(min_stride, (total + max_samples - 1) / max_samples);
    Shell S;
    S.reserve(total / stride + 1);
    // A mask on the image's own grid is read by index (the voxel holding a
    // voxel centre is that voxel); on another grid, by position.
    const bool mask_on_grid = excluded && excluded->dims() == G.dims && excluded->spacing() == sp;
    std::size_t skip = 0;  // samples to skip before the next kept one (counter % stride)
    for (std::size_t ri = 0; ri < runs.size(); ++ri) {
        const Run& r = runs[ri];
        if constexpr (requires { at.prefetch(std::size_t{}, std::size_t{}, std::size_t{}); }) {
            if (ri + 6 < runs.size()) {  // both ends of a run six ahead (a run spans two or three lines)
                const Run& ahead = runs[ri + 6];
                const auto ja = static_cast<std::size_t>(ahead.j), ka = static_cast<std::size_t>(ahead.k);
                at.prefetch(static_cast<std::size_t>(ahead.a), ja, ka);
                at.prefetch(static_cast<std::size_t>(ahead.b), ja, ka);
            }
        }
        const double y = (r.j + 0.5) * sp.y, z = (r.k + 0.5) * sp.z;
        // Every stride-th voxel of the shell, counted across runs: the kept
        // ones are stepped to directly (a paper-size shell holds a million
        // voxels for 40,000 samples).
        const auto len = static_cast<std::size_t>(r.b - r.a + 1);
        if (skip >= len) {
            skip -= len;
            S.end_row(y, z);
            continue;
        }
        const std::size_t first = skip, last = first + (len - 1 - first) / stride * stride;  // offsets kept
        skip = stride - 1 - (len - 1 - last);  // left to skip in the next run
        const MaskRow mask(excluded, mask_on_grid, r.j, r.k, y, z);
        for (auto i = r.a + static_cast<std::ptrdiff_t>(first); i <= r.b; i += static_cast<std::ptrdiff_t>(stride)) {
            const double x = (i + 0.5) * sp.x;
            if (wall && wall->excluded(x, y, z)) continue;
            if (mask.excluded(i, x)) {
                if (n_excluded) ++*n_excluded;
                continue;
            }
            S.add(x, y, z, at(static_cast<std::size_t>(i), static_cast<std::size_t>(r.j), static_cast<std::size_t>(r.k)));
        }
        S.end_row(y, z);  // the two runs of a row through the shell's hole close as two rows
    }
    add_neighbours(S, nbrs);
    return S;
}

struct Job {
    const RefineOptions* opt;
    Geometry G;
    double voxel;        // smallest voxel size
    double blur_um = 0;  // median blur s of the last round's fits (0: none yet): the scanner's, alike for every bead
    double median_R_um = 0;  // median radius of the last round's fits (0: none yet)
    std::optional<Container> container;  // the options', its plate fitted after the first round (fit_plate)
    bool plate = false;                  // its bottom plate and hole are known
};

// Half-width of a bead's first shell at full-resolution voxel `voxel`: 3
// voxels plus 1.5 detection voxels (how far off a detection can start).
double first_shell_um(const RefineOptions& o, double voxel) {
    return o.shell_um > 0 ? o.shell_um : 3.0 * voxel + 1.5 * std::max(voxel, o.detection_voxel_um);
}

// One bead, one round: shells re-centred on the fit (see early below).
template <class At>
Fit refine_one(const At& at, const Job& job, const Fit& start, const std::vector<const Fit*>& nbrs, bool last,
               bool use_mask = true, bool retry = true, bool use_blobs = true, bool hold_blur = false) {
    const RefineOptions& o = *job.opt;
    const double w0 = first_shell_um(o, job.voxel);
    // Samples within the margin of the wall are left out: the wall (far
    // brighter than glass) blurs into them. Two blur widths keep its blur out
    // (at one, it pulled wall beads' centres 0.8 um towards the wall on
    // `medium`); every voxel more loses edge on the wall's side and pulls the
    // centre the other way (3 voxels: 0.65 um away from it).
    const double margin = o.wall_margin_um >= 0 ? o.wall_margin_um : 2.0 * std::max(job.voxel, job.blur_um);
    const std::optional<WallCut> wall_cut =
        job.container ? std::optional<WallCut>(WallCut(*job.container, margin, job.plate)) : std::nullopt;
    const WallCut* const wall = wall_cut ? &*wall_cut : nullptr;
    // A start that is already a fit (a later round: only the neighbours'
    // model changed) needs no wide first shell and may stop after one pass.
    const bool refit = start.ok;
    // A round with a later one (detected at full resolution, where the start
    // is within a voxel or so, or starting from a fit) only needs a start for
    // that round and the neighbours' model: one shell once the fit is
    // plausible (the later round re-centres its shell until the fit stops
    // moving) and a looser LM stop. Detected at a coarser scale, the first
    // fit re-centres as before. (`medium` at 1/2 with the coarse round, 3
    // runs each: refinement 2.10-2.16 -> 1.90-1.94 s, centre RMS 1.602 um
    // both; the paper's size: 0.180 -> 0.164 um, the same time.)
    const bool early = !last && (refit || o.detection_voxel_um <= 1.5 * job.voxel);
    Fit p = start;
    p.ok = false;
    p.coarse = false;
    double w = refit ? std::max(3.0 * job.voxel, 3.5 * p.s) : std::max(w0, 2.5 * p.s);
    // Plausibility: the edge must be glass over air and the fit near the start.
    // The fit's sphere within reach (times `times`) of the start: centre and radius.
    auto near_start = [&](const Fit& f, double times = 1.0) {
        const double shift = std::sqrt((f.c[0] - start.c[0]) * (f.c[0] - start.c[0]) +
                                       (f.c[1] - start.c[1]) * (f.c[1] - start.c[1]) +
                                       (f.c[2] - start.c[2]) * (f.c[2] - start.c[2]));
        const double reach = times * (0.35 * start.R + w0);
        return std::abs(f.R - start.R) < reach && shift < reach;
    };
    auto plausible = [&](const Fit& f) {
        return f.ok && f.bin > f.bout && f.s > 0.15 * job.voxel && f.s < 0.5 * start.R && near_start(f);
    };
    // A blur below 1/1.5 of the beads' median: the fit bent to a splash.
    auto blur_low = [&](const Fit& f) { return job.blur_um > 0 && f.s < job.blur_um / 1.5; };
    // Shells re-centred on the last fit until it stops moving (a bad cut at
    // the detection scale can start the fit a voxel or more off).
    bool masked = false;
    // Detected at full resolution, the first round only brings the fit
    // within a fraction of a voxel for the next one (which starts from it
    // and refits every sample): every other shell voxel serves it as well at
    // half the cost (`medium` seeds 1 / 2: refinement 2.5 -> 2.1 s, centre
    // RMS 1.35 -> 1.34 / 1.36 -> 1.36 um). From a coarser detection the fit
    // must re-centre first, and half a shell made that take more passes
    // (and cost seed 1 a bead: centre RMS 1.67 -> 3.65 um). A start from
    // the coarse round has re-centred already (within about a tenth of a
    // voxel) and takes half a shell too (`medium` at 1/2, seeds 1 / 2: the
    // run 1.12 -> 1.05 s, centre RMS 1.601 -> 1.599 / 1.476 -> 1.483 um).
    const std::size_t stride = early && (!refit || start.coarse) ? 2 : 1;
    // Where the mask would apply in the last round, the splashes that reach
    // the shell are fitted beside the bead instead (splash_blob_fit.hpp),
    // three at most; if that fit fails, the mask as before. The middle round
    // only places the bead for the last, and the mask serves it (with the
    // blobs in both rounds: refinement of `medium` at 1/2 0.677 -> 0.698 s,
    // centre RMS 1.296 -> 1.291 um, at full scale 1.304 -> 1.302, seed 2
    // 1.333 -> 1.329, `small` the same).
    std::vector<BlobFit> blobs;
    if (refit && last && use_mask && use_blobs && o.excluded && o.splashes) {
        blobs = blobs_near(*o.splashes, start.c, start.R, w);
        if (blobs.size() > 3) blobs.clear();
        // Blobs over less than 6 % of the sphere cost the mask few samples
        // and the fit beside them more time than it gains (`medium` at 1/2:
        // 253 -> 106 beads fitted beside splashes, refinement 0.765 ->
        // 0.711 s against 0.67 s with the mask alone; centre RMS 1.287 ->
        // 1.291 um, at full scale 1.292 -> 1.302, `small` 1.046 -> 1.052).
        if (shell_share(blobs, start.c, start.R) < 0.06) blobs.clear();
    }
    bool modelled = !blobs.empty();
    std::vector<double> fn_neighbours, resid;  // the neighbours' part of S.FN; the samples near the blobs and the bead's residual there
    for (int pass = 0; pass < 4; ++pass) {
        // The excluded voxels (splashes) are left out once the start is a
        // fit: from a detection that is a voxel or more off, half a shell
        // (a splash and the wall) can leave too little edge to find the way.
        // A splash over most of the shell (three quarters) leaves too little
        // edge to fit at all: the robust fit on the whole shell is the better
        // of two bad choices. Half a shell still fits well (one `medium` bead
        // 8.1 -> 2.5 um; falling back from half: centre RMS 1.48 / 1.45 um on
        // seeds 1 / 2, from three quarters 1.35 / 1.36 um); where it does
        // not, the blur runs off and the check after the passes falls back.
        std::size_t n_masked = 0;
        // The wide first shell of a start from the detection only brings the
        // fit near enough for the narrow ones after it: every other voxel
        // serves it (`medium` at 1/2: the run 1.27 -> 1.21 s, 5 interleaved;
        // centre RMS 1.599 -> 1.597 um, seed 2 1.483 -> 1.480, small 1.356
        // -> 1.351; the paper's size: refinement 10.3 -> 9.2 s, the same
        // centre and radius RMS). Half of every pass cost a bead, above.
        const std::size_t pass_stride = (!refit && !last && pass == 0) ? 2 : stride;
        // The shell with the mask, or whole where the mask would take three quarters.
        auto shell = [&](const Volume<uint8_t>* mask) {
            n_masked = 0;
            Shell s = gather(at, job.G, p, w, o.max_samples, pass_stride, nbrs, wall, mask, &n_masked);
            if (n_masked > 3 * s.size()) s = gather(at, job.G, p, w, o.max_samples, pass_stride, nbrs, wall, nullptr), n_masked = 0;
            return s;
        };
        auto S = shell(refit && use_mask && !modelled ? o.excluded : nullptr);
        if (S.size() < 50) return start;
        if (pass == 0 && job.blur_um > 0 && (n_masked || modelled || (refit && blur_low(p)))) {
            // The last fit saw the splash: its blur and fringe may have bent
            // to it (a 6 um blur for a 29 um one); start from the scanner's
            // blur, the fringe and levels follow from it (solve_levels).
            p.s = job.blur_um;
            p.f = 0;
        }
        masked = masked || n_masked;
        if (modelled) {
            if (pass == 0) fn_neighbours = S.FN;
            add_blob_values(blobs, S.x.data(), S.y.data(), S.z.data(), S.size(), 1.0, S.FN.data());
        }
        if (pass == 0) solve_levels(S, p, o.fringe);
        if (modelled && pass == 0) {
            // The blobs against what the fit so far (the blobs' start taken
            // out) and the neighbours leave, then the bead beside the blobs
            // so fitted (once, in the first pass: the later ones move the bead by a
            // fraction of a voxel). A blob the fit cannot place (a start
            // from a coarse detection too far off, an ellipsoid's misfit
            // taken for one) is not taken out: the mask as before (the
            // paper's size detected at 1/4: unplaced blobs taken out moved
            // an ellipsoid 0.75 -> 5.2 um).
            S.FN = fn_neighbours;
            const std::vector<std::uint32_t> near = samples_near_blobs(blobs, S.x.data(), S.y.data(), S.z.data(), S.size());
            const std::size_t q = near.size();
            resid.resize(4 * q);
            double *bx = resid.data(), *by = bx + q, *bz = by + q, *be = bz + q;
            residuals_at(S, p, o.fringe, near, be);
            for (std::size_t u = 0; u < q; ++u) bx[u] = S.x[near[u]], by[u] = S.y[near[u]], bz[u] = S.z[near[u]];
            if (fit_blobs(blobs, bx, by, bz, be, q, job.voxel)) {
                add_blob_values(blobs, S.x.data(), S.y.data(), S.z.data(), S.size(), 1.0, S.FN.data());
            } else {
                modelled = false;
                blobs.clear();
                S = shell(o.excluded);
                if (S.size() < 50) return start;
                masked = masked || n_masked;
            }
            solve_levels(S, p, o.fringe);
        }
        const Fit before = p;
        p = levenberg_marquardt(S, p, o.fringe, 20, early ? 0.01 * job.voxel : 0.0, hold_blur && modelled);
        // A sphere that ran far out of reach of its start does not come
        // back: its next shell, centred on it, is wider still (a missed-bead
        // candidate on no bead: R 263 -> 647 -> 30,000 um, 40,000 samples a
        // pass; the same bytes on `medium`, seed 2 and `small` at 1/1 and
        // 1/2). Some fits just out of reach do come back: stopping at the
        // reach itself cost `medium` 0.005 um of centre RMS, and stopping on
        // a blur over half the radius cost seed 2 a bead at 1/2.
        if (!near_start(p, 2.0)) break;
        w = std::max(3.0 * job.voxel, 3.5 * p.s);
        const double moved = std::sqrt((p.c[0] - before.c[0]) * (p.c[0] - before.c[0]) +
                                       (p.c[1] - before.c[1]) * (p.c[1] - before.c[1]) +
                                       (p.c[2] - before.c[2]) * (p.c[2] - before.c[2])) +
                             std::abs(p.R - before.R);
        // A refit with a later round to follow stops once it moved less than
        // half a voxel: the shell it stands on is placed well enough, and
        // the next round re-centres (`medium` at 1/2: the middle round 1612
        // -> 1002 shells, 0.32 -> 0.18 s; centre RMS 1.602 -> 1.604 um, seed
        // 2 1.499 -> 1.501, small 1.351 -> 1.353). Stopping every refit after
        // one shell kept a splash that had moved further (seed 2 at full
        // scale: one false bead more).
        const double settled = early && refit ? 0.5 : 0.05;
        if ((pass >= 1 || refit) && moved < settled * job.voxel) break;
        // A coarse round's fit is within about a tenth of a voxel: its first
        // full-resolution shell is placed well enough, and the next round
        // re-centres (`medium` at 1/2: refinement 1.17-1.19 -> 1.02-1.04 s,
        // centre RMS 1.602 -> 1.601 um, seed 2 1.478 -> 1.476 um).
        if (early && (!refit || start.coarse) && plausible(p)) break;
    }
    // What is left of a shell under a splash can let the blur run off (a
    // splash over a small bead): then the whole shell, splash and all.
    const bool blur_off = blur_low(p) || (job.blur_um > 0 && p.s > 1.5 * job.blur_um);
    // A splash modelled beside a missed-bead candidate (RefineOptions::held:
    // the recovery, whose candidates under a splash at the wall lost their
    // glass to the bright exclusion) can take part of the bead's own blur
    // (`small`'s 146: its fit 4 um from the truth, its blur 6 um for the
    // scanner's 19): once more, the blur held at the scanner's. Not for the
    // detected beads: there it kept a splash's piece at the wall (`medium`
    // at 1/2, one false bead more, nothing else changed).
    if (modelled && plausible(p) && blur_off && !hold_blur && o.held)
        return refine_one(at, job, start, nbrs, last, use_mask, retry, use_blobs, true);
    if (modelled && (!plausible(p) || blur_off)) return refine_one(at, job, start, nbrs, last, true, retry, false);
    if (masked && (!plausible(p) || blur_off)) return refine_one(at, job, start, nbrs, last, false, retry, false);
    const bool ok = plausible(p);
    if (!ok) {
        // A bad cut starts small and off its bead, and the fit can fail from
        // there: once more from the beads' median radius at the same centre,
        // kept only if it finds a bead-sized ball (a failed fit of debris or
        // of a splash's piece then stays failed, and is dropped).
        if (retry && job.median_R_um > 0 && start.R < 0.85 * job.median_R_um) {
            Fit wider = start;
            wider.R = job.median_R_um;
            const Fit f = refine_one(at, job, wider, nbrs, last, use_mask, false, use_blobs);
            if (f.ok && f.R > 0.75 * job.median_R_um) return f;
        }
        Fit f = start;
        f.ok = false;
        return f;
    }
    p.beside_splashes = modelled;
    return p;
}

template <class At>
void refine_round(const At& at, const Job& job, const std::vector<std::size_t>& which, const std::vector<Fit>& prev,
                  std::vector<Fit>& next, const std::vector<std::vector<std::size_t>>& nbr_of, int threads, bool last) {
    const auto n = static_cast<std::ptrdiff_t>(which.size());
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
    for (std::ptrdiff_t t = 0; t < n; ++t) {
        const std::size_t b = which[t];
        std::vector<const Fit*> nb;
        for (std::size_t j : nbr_of[b]) nb.push_back(&prev[j]);
        next[b] = refine_one(at, job, prev[b], nb, last);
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

// Median of a field of the fits among fs (0 when none is a fit yet).
double median_of(const std::vector<Fit>& fs, double Fit::*field) {
    std::vector<double> s;
    for (const Fit& f : fs)
        if (f.ok) s.push_back(f.*field);
    if (s.empty()) return 0.0;
    std::nth_element(s.begin(), s.begin() + static_cast<std::ptrdiff_t>(s.size() / 2), s.end());
    return s[s.size() / 2];
}
double median_blur(const std::vector<Fit>& fs) { return median_of(fs, &Fit::s); }

// The gray value of voxel (i, j, k) of an image in memory, its ring artifacts taken out.
template <class T>
struct VolumeAt {
    const Volume<T>& gray;
    const RingLookup& rings;
    double operator()(std::size_t i, std::size_t j, std::size_t k) const {
        const double v = static_cast<double>(gray(i, j, k));
        return rings.empty() ? v : v - static_cast<double>(rings.at(i, j, k));
    }
    // The shell's rows are a voxel row apart or more: each starts on a
    // cache line the hardware did not fetch ahead.
    void prefetch(std::size_t i, std::size_t j, std::size_t k) const { __builtin_prefetch(&gray(i, j, k)); }
};

// Of n beads, how many lead the list held (RefineOptions::held), and the
// others, refined.
std::size_t held_count(std::size_t n, const RefineOptions& opt) {
    return opt.held ? std::min(n, opt.held->interior_level.size()) : 0;
}
std::vector<std::size_t> refined_indices(std::size_t n, const RefineOptions& opt) {
    const std::size_t held = held_count(n, opt);
    std::vector<std::size_t> which(n - held);
    std::iota(which.begin(), which.end(), held);
    return which;
}

// The coarse round (RefineOptions::coarse): every bead fitted once on the
// detection-scale image, where a shell holds K^3 times fewer voxels, so that
// the full-resolution rounds start from a fit (a narrow shell, one or two
// passes) instead of re-centring wide shells on the full image. The shell
// keeps the half-width the full-resolution first round would use. A fit that
// moved more than one coarse voxel from its start (centre or radius) is not
// kept: such a start was a bad cut, and on 5-voxel beads (`medium` at 1/2) the
// coarse fit of one can settle on a wrong radius (-52 um) that the narrow
// full-resolution shell cannot leave; those beads take the full-resolution
// first round from the detection, as without this round. Returns the
// number of coarse fits kept.
std::size_t coarse_round(const RefineOptions& opt, double full_voxel, std::vector<Fit>& cur,
                         const std::vector<std::vector<std::size_t>>& nbr, int threads) {
    const Volume<float>& img = *opt.coarse;
    Job job{nullptr, {img.dims(), img.spacing(), 0, img.nz()}, std::min({img.spacing().x, img.spacing().y, img.spacing().z})};
    RefineOptions o = opt;
    o.shell_um = first_shell_um(opt, full_voxel);
    o.detection_voxel_um = job.voxel;
    job.opt = &o;
    const RingLookup rings = opt.rings ? RingLookup(*opt.rings, img.dims(), img.spacing()) : RingLookup();
    const VolumeAt<float> at{img, rings};
    const std::vector<std::size_t> all = refined_indices(cur.size(), opt);
    std::vector<Fit> next(cur.size());
    // Not the last round: the coarse fit only starts the full-resolution
    // ones, and the looser stop of such a round serves it (`medium` at 1/2,
    // 3 runs each: refinement 2.43-2.47 -> 2.10-2.16 s, 874 -> 894 coarse
    // fits kept, centre RMS 1.609 -> 1.602 um).
    refine_round(at, job, all, cur, next, nbr, threads, false);
    std::size_t kept = 0;
    for (std::size_t b : all) {
        const Fit &f = next[b], &s = cur[b];
        const double shift = std::hypot(f.c[0] - s.c[0], f.c[1] - s.c[1], f.c[2] - s.c[2]);
        if (f.ok && shift <= job.voxel && std::abs(f.R - s.R) <= job.voxel) cur[b] = f, cur[b].coarse = true, ++kept;
    }
    return kept;
}

Fit start_of(const Bead& b, double sigma) {
    Fit f;
    f.c[0] = b.centre_um[0], f.c[1] = b.centre_um[1], f.c[2] = b.centre_um[2];
    f.R = b.radius_um;
    f.s = sigma;
    f.ok = false;  // not refined yet
    return f;
}

RefineReport finish(BeadList& beads, const std::vector<Fit>& start, const std::vector<Fit>& fits, std::size_t held) {
    RefineReport rep;
    rep.interior_level.assign(beads.size(), std::numeric_limits<double>::quiet_NaN());
    rep.exterior_level = rep.blur_um = rep.fringe_gray = rep.interior_level;
    for (std::size_t b = held; b < beads.size(); ++b) {
        const Fit& f = fits[b];
        if (!f.ok) {
            ++rep.failed;
            continue;
        }
        ++rep.refined;
        rep.beside_splashes += f.beside_splashes;
        rep.interior_level[b] = f.bin, rep.exterior_level[b] = f.bout;
        rep.blur_um[b] = f.s, rep.fringe_gray[b] = f.f;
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

// The fits every round starts from: the beads as given, blur sigma0; held
// beads (RefineOptions::held) as fits with their earlier edges.
std::vector<Fit> starts_of(const BeadList& beads, double sigma0, const RefineOptions& opt) {
    std::vector<Fit> start(beads.size());
    for (std::size_t b = 0; b < beads.size(); ++b) start[b] = start_of(beads[b], sigma0);
    if (opt.held) {
        const RefineReport& h = *opt.held;
        for (std::size_t b = 0; b < std::min(beads.size(), h.interior_level.size()); ++b) {
            Fit& f = start[b];
            if (b < h.blur_um.size() && std::isfinite(h.blur_um[b]) && std::isfinite(h.interior_level[b])) {
                f.s = h.blur_um[b], f.f = h.fringe_gray[b];
                f.bin = h.interior_level[b], f.bout = h.exterior_level[b];
            }
            f.ok = true;  // held: a neighbour at its fit, never refitted
        }
    }
    return start;
}

// The refinement's threads: RefineOptions::threads, or OpenMP's default.
int team_size(const RefineOptions& opt) {
    if (opt.threads > 0) return opt.threads;
#ifdef _OPENMP
    return omp_get_max_threads();
#else
    return 1;
#endif
}

// The end of a round: a failed fit keeps its previous values for the
// neighbours' model (no longer a coarse fit: it has had its full-resolution
// round), and the round's fits become the current ones.
void end_round(std::vector<Fit>& cur, std::vector<Fit>& next) {
    for (std::size_t b = 0; b < cur.size(); ++b)
        if (!next[b].ok) next[b] = cur[b], next[b].coarse = false;
    cur = std::move(next);
}

}  // namespace

double blurred_ball(double rho, double R, double s) {
    if (rho < 1e-9 * std::max(1.0, R)) return std::erf(R / (s * std::numbers::sqrt2)) - 2 * R * kInvSqrt2Pi / s * std::exp(-0.5 * R * R / (s * s));
    const double u = (R - rho) / s, v = (R + rho) / s;
    return Phi(u) - Phi(-v) - s / rho * kInvSqrt2Pi * (std::exp(-0.5 * u * u) - std::exp(-0.5 * v * v));
}

namespace {

// The bottom plane and hole of the job's container (found in the image,
// which gives the wall alone), fitted to the round's fits as fit_container
// fits them to a bead list; the wall's cylinder is kept. Left as it was
// when the fit fails, or finds beads in the hole without fixing its radius:
// the refinement then cuts at the wall only.
void fit_plate(Job& job, const std::vector<Fit>& fits) {
    if (!job.opt->fit_plate || job.plate || !job.container) return;
    BeadList list;
    for (std::size_t b = 0; b < fits.size(); ++b) {
        if (!fits[b].ok) continue;
        Bead bead;
        bead.id = static_cast<std::int64_t>(b + 1);
        bead.centre_um = {fits[b].c[0], fits[b].c[1], fits[b].c[2]};
        bead.radius_um = fits[b].R;
        list.push_back(bead);
    }
    try {
        ContainerFitOptions o;
        o.accept_ill_conditioned = true;
        const ContainerFitResult f = fit_container(list, o);
        if (f.hole.n_beads_inside > 0 && !f.hole.fitted) return;
        Container& c = *job.container;
        c.bottom_point_um = f.container.bottom_point_um;
        c.bottom_normal = f.container.bottom_normal;
        c.hole_radius_um = f.container.hole_radius_um;
        c.hole_depth_um = f.container.hole_depth_um;
        c.hole_center_um = f.container.hole_center_um;
        job.plate = true;
    } catch (const std::exception&) {
    }
}

}  // namespace

template <class T>
RefineReport refine_beads(const Volume<T>& gray, BeadList& beads, const RefineOptions& opt, const Progress& progress) {
    check_beads(beads);
    if (gray.size() == 0) throw InvalidInput("refine: the gray image is empty");
    Job job{&opt, {gray.dims(), gray.spacing(), 0, gray.nz()}, std::min({gray.spacing().x, gray.spacing().y, gray.spacing().z})};
    job.container = opt.container, job.plate = opt.plate_known && opt.container;
    const std::vector<Fit> start = starts_of(beads, opt.initial_sigma_um > 0 ? opt.initial_sigma_um : job.voxel, opt);
    std::vector<Fit> cur = start;
    const auto nbr = neighbours(beads, 8.0 * job.voxel + 2 * opt.detection_voxel_um);
    const std::vector<std::size_t> all = refined_indices(beads.size(), opt);
    const RingLookup rings = opt.rings ? RingLookup(*opt.rings, gray.dims(), gray.spacing()) : RingLookup();
    const VolumeAt<T> at{gray, rings};
    const int threads = team_size(opt);
    const std::size_t coarse_kept = opt.coarse ? coarse_round(opt, job.voxel, cur, nbr, threads) : 0;
    const int rounds = std::max(1, opt.rounds);
    for (int r = 0; r < rounds; ++r) {
        job.blur_um = median_blur(cur), job.median_R_um = median_of(cur, &Fit::R);
        std::vector<Fit> next(beads.size());
        refine_round(at, job, all, cur, next, nbr, threads, r + 1 == rounds);
        end_round(cur, next);
        if (r + 1 < rounds) fit_plate(job, cur);
        progress.report(double(r + 1) / rounds);
    }
    RefineReport rep = finish(beads, start, cur, held_count(beads.size(), opt));
    rep.coarse_kept = coarse_kept;
    rep.plate_cut = job.plate;
    rep.container = job.container;
    return rep;
}

template RefineReport refine_beads(const Volume<uint8_t>&, BeadList&, const RefineOptions&, const Progress&);
template RefineReport refine_beads(const Volume<uint16_t>&, BeadList&, const RefineOptions&, const Progress&);
template RefineReport refine_beads(const Volume<float>&, BeadList&, const RefineOptions&, const Progress&);

namespace {

// The refinement from a TIFF stack, its slices held in a ring of the file's
// own voxel type T (uint8 at the paper's size: a quarter of float slices).
// A slice is read into its place in the ring as it is stored, with no
// conversion, copy or ring correction of the whole slice: the samples take
// their ring offset as they are read (RingAt: RingLookup::at, the
// interpolation RingLookup::subtract applies to a whole slice), so each
// sample is the same float. At the paper's size each round reads every slice once more, and
// converting, copying and correcting 2.5 M voxels per slice cost more than
// the fits.
template <class T>
RefineReport refine_from_slices(TiffSlabReader& reader, const Spacing& spacing, BeadList& beads,
                                const RefineOptions& opt, const Progress& progress) {
    const Dims dims = reader.info().dims;
    Job job{&opt, {dims, spacing, 0, 0}, std::min({spacing.x, spacing.y, spacing.z})};
    job.container = opt.container, job.plate = opt.plate_known && opt.container;
    const std::vector<Fit> start = starts_of(beads, opt.initial_sigma_um > 0 ? opt.initial_sigma_um : job.voxel, opt);
    std::vector<Fit> cur = start;
    const auto nbr = neighbours(beads, 8.0 * job.voxel + 2 * opt.detection_voxel_um);
    const double w0 = first_shell_um(opt, job.voxel);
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
    // The window is sized in float slices, as when the ring held floats: the
    // same windows give the same batches and the same slice bounds, so the
    // same bead lists; an 8-bit stack's ring takes a quarter of the budget.
    const double slice_mb = double(dims.slice()) * 4.0 / 1048576.0;
    const std::size_t H = std::min<std::size_t>(dims.nz, std::max<std::size_t>(need + 16, static_cast<std::size_t>(opt.slab_memory_mb / slice_mb)));
    // Not zeroed: only slices read into it are ever read (slot_slice), and
    // a slot never read costs no page (zeroing the whole window cost each
    // refinement of a few missed-bead candidates 2.7 ms on `medium`).
    const std::unique_ptr<T[]> ring_buffer(new T[H * dims.slice()]);
    T* const ring = ring_buffer.get();
    const RingLookup rings = opt.rings ? RingLookup(*opt.rings, dims, spacing) : RingLookup();
    std::vector<std::ptrdiff_t> slot_slice(H, -1);
    RefineReport rep;
    const int threads = team_size(opt);
    struct RingAt {
        const T* ring;
        std::size_t H, slice, nx;
        const RingLookup& rings;
        double operator()(std::size_t i, std::size_t j, std::size_t k) const {
            float v = static_cast<float>(ring[(k % H) * slice + j * nx + i]);
            if (!rings.empty()) v -= rings.at(i, j, k);  // RingLookup::subtract's float operations (0 where it leaves a slice)
            return static_cast<double>(v);
        }
        void prefetch(std::size_t i, std::size_t j, std::size_t k) const { __builtin_prefetch(&ring[(k % H) * slice + j * nx + i]); }
    } const at{ring, H, dims.slice(), dims.nx, rings};
    const std::size_t coarse_kept = opt.coarse ? coarse_round(opt, job.voxel, cur, nbr, threads) : 0;
    const int rounds = std::max(1, opt.rounds);
    for (int r = 0; r < rounds; ++r) {
        job.blur_um = median_blur(cur), job.median_R_um = median_of(cur, &Fit::R);
        std::vector<std::size_t> order = refined_indices(beads.size(), opt);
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
            // The batch's beads need the slices up to the end of their
            // spans only (a few beads, as in the recovery of missed ones,
            // need a few slices, not the window).
            std::size_t kb = k0 + 1;
            for (std::size_t b : batch) kb = std::max(kb, spans[b].second + 1);
            kb = std::min(kb, k1);
            // Read the slices of [k0, kb) not yet in the ring into their
            // places, on the team (pread: the reader is safe to share): while
            // one thread copied them out of the page cache the other waited
            // (paper-size refinement 16.6-17.3 -> 14.9-16.0 s on the team).
            std::vector<std::size_t> missing;
            for (std::size_t k = k0; k < kb; ++k)
                if (slot_slice[k % H] != static_cast<std::ptrdiff_t>(k)) missing.push_back(k);
            std::exception_ptr failed;  // an exception must not leave the parallel loop
#pragma omp parallel for schedule(static) num_threads(threads)
            for (std::size_t m = 0; m < missing.size(); ++m) {
                try {
                    reader.read_raw(missing[m], 1, ring + (missing[m] % H) * dims.slice());
                } catch (...) {
#pragma omp critical(tomodem_refine_read_failure)
                    if (!failed) failed = std::current_exception();
                }
            }
            if (failed) std::rethrow_exception(failed);
            for (std::size_t k : missing) slot_slice[k % H] = static_cast<std::ptrdiff_t>(k);
            rep.slabs_read += missing.size();
            job.G.k_begin = k0;
            job.G.k_end = kb;
            refine_round(at, job, batch, cur, next, nbr, threads, r + 1 == rounds);
            progress.report((r + double(pos) / double(order.size())) / rounds);
        }
        end_round(cur, next);
        if (r + 1 < rounds) fit_plate(job, cur);
    }
    const std::size_t slabs = rep.slabs_read;
    rep = finish(beads, start, cur, held_count(beads.size(), opt));
    rep.slabs_read = slabs;
    rep.coarse_kept = coarse_kept;
    rep.plate_cut = job.plate;
    rep.container = job.container;
    return rep;
}

}  // namespace

RefineReport refine_beads_from_tiff(const std::string& path, const Spacing& spacing, BeadList& beads,
                                    const RefineOptions& opt, const Progress& progress) {
    TiffSlabReader reader(path);
    return refine_beads_from_tiff(reader, spacing, beads, opt, progress);
}

RefineReport refine_beads_from_tiff(TiffSlabReader& reader, const Spacing& spacing, BeadList& beads,
                                    const RefineOptions& opt, const Progress& progress) {
    check_beads(beads);
    switch (reader.info().type) {
        case VoxelType::U8: return refine_from_slices<std::uint8_t>(reader, spacing, beads, opt, progress);
        case VoxelType::U16: return refine_from_slices<std::uint16_t>(reader, spacing, beads, opt, progress);
        case VoxelType::F32: return refine_from_slices<float>(reader, spacing, beads, opt, progress);
    }
    throw InvalidInput("refine: unsupported voxel type of the stack");
}

}  // namespace tomodem
