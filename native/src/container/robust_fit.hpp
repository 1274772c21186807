// A small robust nonlinear least-squares engine for the container fits:
// Levenberg-Marquardt (Marquardt's diagonal scaling) on a locally parametrised
// model that is re-centred after every accepted step, inside Tukey-biweight
// IRLS, inside an iterated choice of the points that belong to the surface
// (|residual| within a gap tolerance). Models have at most 5 parameters, so the
// normal equations are formed directly (p x p) and solved by LDLT.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <limits>
#include <vector>

#include "tomodem/eigen.hpp"
#include "tomodem/error.hpp"

namespace tomodem::detail {

inline double median_of(std::vector<double> v) {
    if (v.empty()) return 0.0;
    const std::size_t m = v.size() / 2;
    std::nth_element(v.begin(), v.begin() + m, v.end());
    double hi = v[m];
    if (v.size() % 2 == 1) return hi;
    const double lo = *std::max_element(v.begin(), v.begin() + m);
    return 0.5 * (lo + hi);
}

// Tukey biweight with tuning constant 4.685 (95% efficiency at the normal law).
inline double tukey_weight(double e, double sigma) {
    const double c = 4.685 * sigma;
    if (!(std::fabs(e) < c)) return 0.0;
    const double t = e / c;
    return (1 - t * t) * (1 - t * t);
}

inline double huber_weight(double e, double sigma) {
    const double k = 1.345 * sigma;
    const double a = std::fabs(e);
    return a <= k ? 1.0 : k / a;
}

// Model concept (P parameters):
//   using State = ...;
//   static constexpr int P;
//   double residual(const State&, std::size_t i, double* jac_row) const;  // jac_row may be null
//   State step(const State&, const Eigen::Matrix<double,P,1>&) const;
//   State recentre(const State&, const std::vector<double>& w) const;
//   std::size_t size() const;
template <class Model>
struct RobustResult {
    typename Model::State state;
    std::vector<double> residuals, weights;
    Eigen::Matrix<double, Model::P, Model::P> normal;  // J^T W J at the solution
    double sigma = 0.0;       // robust scale of the inliers
    double s2 = 0.0;          // weighted residual variance (for the covariance)
    bool normal_ok = true;    // J^T W J positive definite
    int n_used = 0;
    int iterations = 0;
};

struct RobustOptions {
    double scale = 1.0;             // length scale (median bead radius)
    double first_tolerance = 1.0;   // round 0 selection |e| <= this
    double user_tolerance = 0.0;    // > 0: fixed tolerance for later rounds
    double tol_min = 0.01, tol_max = 0.15;  // automatic tolerance, in units of scale
    int max_rounds = 12;
    std::size_t min_points = 6;
    const char* what = "fit";
    bool robust = true;  // false: plain least squares over the selection (for comparisons)
};

template <class Model>
class RobustFitter {
public:
    using State = typename Model::State;
    using Vec = Eigen::Matrix<double, Model::P, 1>;
    using Mat = Eigen::Matrix<double, Model::P, Model::P>;

    RobustFitter(const Model& m, RobustOptions o) : m_(m), o_(o) {}

    RobustResult<Model> run(State s) {
        const std::size_t n = m_.size();
        std::vector<double> e(n), w(n, 0.0);
        std::vector<char> sel(n, 0), prev_sel;
        RobustResult<Model> out;
        int total_iters = 0;
        for (int round = 0; round < o_.max_rounds; ++round) {
            compute_residuals(s, e);
            double tol = o_.first_tolerance;
            if (round > 0) {
                tol = o_.user_tolerance > 0 ? o_.user_tolerance
                                            : std::clamp(5.0 * out.sigma, o_.tol_min * o_.scale, o_.tol_max * o_.scale);
            }
            std::size_t count = 0;
            for (std::size_t i = 0; i < n; ++i) {
                sel[i] = std::fabs(e[i]) <= tol;
                count += sel[i];
            }
            if (count < o_.min_points) {
                throw InvalidInput(std::string(o_.what) + ": only " + std::to_string(count) +
                                   " beads lie within " + fmt(tol) + " um of the surface; at least " +
                                   std::to_string(o_.min_points) + " are needed for " +
                                   std::to_string(Model::P) + " unknowns");
            }
            const bool huber = round == 0;
            // IRLS with the selection fixed.
            for (int irls = 0; irls < 60; ++irls) {
                compute_residuals(s, e);
                std::vector<double> abs_sel;
                abs_sel.reserve(count);
                for (std::size_t i = 0; i < n; ++i)
                    if (sel[i]) abs_sel.push_back(std::fabs(e[i]));
                const double sigma = std::max(1.4826 * median_of(abs_sel), 1e-7 * o_.scale);
                out.sigma = sigma;
                std::vector<double> w_new(n, 0.0);
                for (std::size_t i = 0; i < n; ++i) {
                    if (sel[i]) {
                        w_new[i] = !o_.robust ? 1.0 : huber ? huber_weight(e[i], sigma) : tukey_weight(e[i], sigma);
                    }
                }
                double dw = 0;
                for (std::size_t i = 0; i < n; ++i) dw = std::max(dw, std::fabs(w_new[i] - w[i]));
                w.swap(w_new);
                s = m_.recentre(s, w);
                const int it = levenberg_marquardt(s, w);
                total_iters += it;
                if (dw < 1e-6 && it <= 1) break;
            }
            if (!prev_sel.empty() && prev_sel == sel && round > 1) break;
            prev_sel = sel;
        }
        compute_residuals(s, e);
        out.state = s;
        out.residuals = e;
        out.weights = w;
        out.iterations = total_iters;
        // Covariance of the classical least-squares fit over the inliers (weight > 0):
        // s^2 = sum e^2 / (n - p), J^T J over the same points.
        std::vector<double> inlier(n, 0.0);
        for (std::size_t i = 0; i < n; ++i) {
            inlier[i] = w[i] > 0 ? 1.0 : 0.0;
            out.n_used += w[i] > 0;
        }
        Vec g;
        double cost = 0;
        build(s, inlier, out.normal, g, cost);
        out.s2 = out.n_used > Model::P ? cost / double(out.n_used - Model::P) : 0.0;
        Eigen::LDLT<Mat> ldlt(out.normal);
        out.normal_ok = ldlt.info() == Eigen::Success && ldlt.isPositive() &&
                        ldlt.vectorD().minCoeff() > 1e-14 * std::max(1.0, ldlt.vectorD().maxCoeff());
        return out;
    }

private:
    static std::string fmt(double v) {
        char b[32];
        std::snprintf(b, sizeof b, "%.3g", v);
        return b;
    }

    void compute_residuals(const State& s, std::vector<double>& e) const {
        for (std::size_t i = 0; i < e.size(); ++i) e[i] = m_.residual(s, i, nullptr);
    }

    void build(const State& s, const std::vector<double>& w, Mat& a, Vec& g, double& cost) const {
        a.setZero();
        g.setZero();
        cost = 0;
        double row[Model::P];
        for (std::size_t i = 0; i < w.size(); ++i) {
            if (w[i] <= 0) continue;
            const double e = m_.residual(s, i, row);
            const Eigen::Map<const Vec> j(row);
            a.noalias() += w[i] * j * j.transpose();
            g.noalias() += w[i] * e * j;
            cost += w[i] * e * e;
        }
    }

    double cost_of(const State& s, const std::vector<double>& w) const {
        double c = 0;
        for (std::size_t i = 0; i < w.size(); ++i) {
            if (w[i] <= 0) continue;
            const double e = m_.residual(s, i, nullptr);
            c += w[i] * e * e;
        }
        return c;
    }

    // Minimises sum w e^2 with the weights fixed; returns the accepted steps.
    int levenberg_marquardt(State& s, const std::vector<double>& w) const {
        double lambda = 1e-3;
        int accepted = 0;
        for (int it = 0; it < 100; ++it) {
            Mat a;
            Vec g;
            double cost = 0;
            build(s, w, a, g, cost);
            if (cost <= 0) return accepted;
            bool improved = false;
            Vec delta;
            for (int tries = 0; tries < 30; ++tries) {
                Mat damped = a;
                for (int k = 0; k < Model::P; ++k) damped(k, k) += lambda * std::max(a(k, k), 1e-300);
                delta = damped.ldlt().solve(-g);
                if (!delta.allFinite()) {
                    lambda *= 10;
                    continue;
                }
                State trial = m_.recentre(m_.step(s, delta), w);
                const double c = cost_of(trial, w);
                if (c <= cost) {
                    s = trial;
                    lambda = std::max(lambda / 3, 1e-12);
                    improved = true;
                    break;
                }
                lambda *= 4;
            }
            if (!improved) return accepted;
            ++accepted;
            // Converged when the predicted change of cost is negligible.
            const double predicted = -g.dot(delta);
            if (predicted <= 1e-12 * cost + 1e-30) return accepted;
        }
        return accepted;
    }

    const Model& m_;
    RobustOptions o_;
};

}  // namespace tomodem::detail
