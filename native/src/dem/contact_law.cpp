#include "dem/contact_law.hpp"

#include <numbers>

namespace tomodem::dem {

NormalPropagator::NormalPropagator(double restitution, double contact_time_s, double dt)
    : a_(-std::log(restitution) / contact_time_s),
      wd_(std::numbers::pi / contact_time_s),
      w0sq_(wd_ * wd_ + a_ * a_),
      inv_w0sq_(1.0 / w0sq_),
      dt_(dt) {
    const double E = std::exp(-a_ * dt), c = std::cos(wd_ * dt), s = std::sin(wd_ * dt);
    phi_[0] = E * (c + a_ / wd_ * s);
    phi_[1] = E * s / wd_;
    phi_[2] = -E * w0sq_ / wd_ * s;
    phi_[3] = E * (c - a_ / wd_ * s);
}

void NormalPropagator::evolve(double d0, double v0, double b, double tau, double& d, double& v) const {
    const double eq = b / w0sq_;
    const double y0 = d0 - eq;
    const double E = std::exp(-a_ * tau), c = std::cos(wd_ * tau), s = std::sin(wd_ * tau);
    d = eq + E * (y0 * (c + a_ / wd_ * s) + v0 * s / wd_);
    v = E * (-y0 * w0sq_ / wd_ * s + v0 * (c - a_ / wd_ * s));
}

double NormalPropagator::exit_time(double d0, double v0, double b, double tau) const {
    // d(0) >= 0 > d(tau): bracketed root of a smooth function, by the
    // Illinois variant of regula falsi (superlinear, never leaves the bracket).
    double lo = 0.0, hi = tau, flo = d0, fhi, v;
    evolve(d0, v0, b, tau, fhi, v);
    if (flo <= 0.0) return 0.0;
    int side = 0;
    for (int it = 0; it < 100; ++it) {
        double t = (lo * fhi - hi * flo) / (fhi - flo);
        if (!(t > lo && t < hi)) t = 0.5 * (lo + hi);
        double ft;
        evolve(d0, v0, b, t, ft, v);
        if (ft > 0.0) {
            lo = t, flo = ft;
            if (side == -1) fhi *= 0.5;
            side = -1;
        } else {
            hi = t, fhi = ft;
            if (side == 1) flo *= 0.5;
            side = 1;
        }
        if (hi - lo <= 1e-14 * tau) break;
    }
    return hi;
}

NormalStep NormalPropagator::step_general(double d0, double v0, double b) const {
    const double dt = dt_;
    NormalStep r;
    const double d_free = d0 + v0 * dt + 0.5 * b * dt * dt;
    const double v_free = v0 + b * dt;
    if (d0 < 0.0) {
        if (d_free < 0.0) {  // stays apart over the step
            r.d1 = d_free, r.v1 = v_free;
            return r;
        }
        // Touches at t0: first root of the free-flight quadratic in (0, dt].
        double lo = 0.0, hi = dt;
        for (int it = 0; it < 60 && hi - lo > 1e-15 * dt; ++it) {
            const double t = 0.5 * (lo + hi);
            (d0 + v0 * t + 0.5 * b * t * t < 0.0 ? lo : hi) = t;
        }
        const double t0 = hi, rest = dt - t0;
        const double vc = v0 + b * t0;
        double d, v;
        evolve(0.0, vc, b, rest, d, v);
        if (d < 0.0) {  // in and out within one step
            const double t1 = exit_time(0.0, vc, b, rest);
            evolve(0.0, vc, b, t1, d, v);
            const double after = rest - t1;
            d = 0.0 + v * after + 0.5 * b * after * after, v = v + b * after;
            r.time_in_contact = t1;
        } else {
            r.time_in_contact = rest;
        }
        r.d1 = d, r.v1 = v;
    } else {
        const double eq = b * inv_w0sq_, y0 = d0 - eq;
        double d = eq + phi_[0] * y0 + phi_[1] * v0;
        double v = phi_[2] * y0 + phi_[3] * v0;
        r.time_in_contact = dt;
        if (d < 0.0) {  // separates at t1 < dt, free flight after
            const double t1 = exit_time(d0, v0, b, dt);
            evolve(d0, v0, b, t1, d, v);
            const double after = dt - t1;
            d = v * after + 0.5 * b * after * after, v = v + b * after;
            r.time_in_contact = t1;
        }
        r.d1 = d, r.v1 = v;
    }
    r.j_per_m = v_free - r.v1;
    r.p_per_m = d_free - r.d1;
    return r;
}

}  // namespace tomodem::dem
