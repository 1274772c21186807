// The normal contact law integrated exactly over a step.
//
// The overlap d of a pair obeys, while d > 0, the linear spring-dashpot
//     d'' + 2 a d' + w0^2 d = b,   a = -ln(e_n)/t_n,  w0^2 = (pi/t_n)^2 + a^2,
// with b the relative external acceleration along the normal (gravity on a
// wall contact). a and w0 do not depend on the pair's mass (k = m_eff w0^2,
// gamma = 2 m_eff a), so one propagator matrix serves every pair. Over a step
// the state (d, d') moves by the oscillator's exact solution; where the pair
// touches or separates within the step, the free flight before / after the
// crossing is joined at the crossing instant. The step's effect on the pair,
// relative to free flight, is a velocity impulse J and a position impulse P
// (per unit effective mass), split between the two beads by their masses.
#pragma once

#include <cmath>

namespace tomodem::dem {

struct NormalStep {
    double d1 = 0.0, v1 = 0.0;  // overlap and overlap rate at the step's end
    double j_per_m = 0.0;       // integral of F/m_eff over the step (m/s)
    double p_per_m = 0.0;       // double integral of F/m_eff (m)
    double time_in_contact = 0.0;
};

class NormalPropagator {
public:
    NormalPropagator(double restitution, double contact_time_s, double dt);

    // Overlap d0 (m, > 0 overlapping) and rate v0 = d d/dt at the step's start,
    // b the relative acceleration increasing the overlap.
    [[gnu::always_inline]] NormalStep step(double d0, double v0, double b) const {
        // The common case inline: in contact over the whole step. Its
        // products are fused (std::fma) as the vector kernels fuse them.
        if (d0 >= 0.0) {
            const double eq = b * inv_w0sq_, y0 = d0 - eq;
            const double d = std::fma(phi_[1], v0, std::fma(phi_[0], y0, eq));
            if (d >= 0.0) {
                NormalStep r;
                r.d1 = d;
                r.v1 = std::fma(phi_[3], v0, phi_[2] * y0);
                r.time_in_contact = dt_;
                r.j_per_m = std::fma(b, dt_, v0) - r.v1;
                r.p_per_m = std::fma(0.5 * b * dt_, dt_, std::fma(v0, dt_, d0)) - r.d1;
                return r;
            }
        }
        return step_general(d0, v0, b);
    }
    // Any case, with entry and exit inside the step.
    NormalStep step_general(double d0, double v0, double b) const;

    // (d, d') after time tau of contact from (d0, v0), forcing b.
    void evolve(double d0, double v0, double b, double tau, double& d, double& v) const;

    double a() const { return a_; }
    double wd() const { return wd_; }
    double w0_squared() const { return w0sq_; }
    double dt() const { return dt_; }
    // The propagator matrix over dt and 1/w0^2, for the vector pair kernel.
    void coefficients(double (&phi)[4], double& inv_w0sq) const {
        for (int k = 0; k < 4; ++k) phi[k] = phi_[k];
        inv_w0sq = inv_w0sq_;
    }

private:
    // First instant in (0, tau] where the contact trajectory reaches d = 0.
    double exit_time(double d0, double v0, double b, double tau) const;

    double a_, wd_, w0sq_, inv_w0sq_, dt_;
    double phi_[4];  // exact propagator over dt: [y, v] -> [y, v], y = d - b/w0^2
};

}  // namespace tomodem::dem
