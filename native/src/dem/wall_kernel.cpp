// Four bead-wall contacts per call in AVX2 lanes (see wall_kernel.hpp). The
// geometry transcribes Walls::contact (walls.cpp) for the cylinder, the
// bottom plane and the shutter, the rest Engine::wall_impulse (engine.cpp):
// same association, same IEEE operations, branches as lane selects.
#include "dem/wall_kernel.hpp"

#include <algorithm>

#include "dem/avx2_lanes.hpp"
#include "dem/pair_kernel.hpp"

namespace tomodem::dem {

#ifdef TOMODEM_HAVE_AVX2_KERNEL

using namespace avx2;

namespace {

// Walls::contact(kCylinder, x, r) where rho > 0: overlap, inward normal, rho.
TOMODEM_AVX2 void cylinder(const Walls& w, const R3& x, R r, R& overlap, R3& normal, R& rho_out) {
    const R3 rel = x - bc3(w.axis_point());
    const R3 axis = bc3(w.axis_dir());
    const R3 radial = rel - dot(rel, axis) * axis;
    const R rho = norm(radial);
    overlap = rho + r - bc(w.radius());
    normal = (bc(-1.0) / rho) * radial;
    rho_out = rho;
}

// Lanes whose contact is with `wall`.
TOMODEM_AVX2 Mask lane_is(WallSlot* const (&p)[4], int wall) {
    return lanes(p[0]->wall == wall, p[1]->wall == wall, p[2]->wall == wall, p[3]->wall == wall) > bc(0.0);
}

}  // namespace

TOMODEM_AVX2_TARGET unsigned wall_impulses4(const WallKernelState& s, WallSlot* const* pp, Impulse* const* out,
                                            BeadSum* acc, double& max_ov) {
    WallSlot* const p[4] = {pp[0], pp[1], pp[2], pp[3]};
    const BeadState* const b[4] = {&s.bead[p[0]->i], &s.bead[p[1]->i], &s.bead[p[2]->i], &s.bead[p[3]->i]};
    const Walls& walls = *s.walls;
    const double dt = s.dt;
    const R zero = bc(0.0);
    const R3 zero3{zero, zero, zero};
    R r, inv_m_dt, unused;
    const R3 x = load_field(b, &BeadState::x, r);
    const R3 v = load_field(b, &BeadState::v, inv_m_dt);
    const Mask is_cyl = lane_is(p, kCylinder), is_bottom = lane_is(p, kBottom), is_shutter = lane_is(p, kShutter);

    // Walls::contact. Cylinder lanes: its cylinder case, and the same at the
    // mid-step position for the normal the impulse is applied along.
    R ov_c, rho_c, ov_m, rho_m;
    R3 n_c, n_m;
    cylinder(walls, x, r, ov_c, n_c, rho_c);
    cylinder(walls, x + bc(0.5 * dt) * v, r, ov_m, n_m, rho_m);
    // Bottom lanes: the plane outside the hole; shutter lanes: the shutter.
    const R3 nb = bc3(walls.bottom_normal());
    const R3 rel = x - bc3(walls.hole_centre());
    const R h = dot(rel, nb);
    const R rho_b = norm(rel - h * nb);
    const Mask on_plane = walls.hole_radius() <= 0.0 ? (zero >= zero) : (rho_b >= bc(walls.hole_radius()));
    const Mask geometry = (is_cyl & (rho_c > zero) & (rho_m > zero)) | (is_bottom & on_plane) | is_shutter;
    const R overlap = select(is_cyl, ov_c, select(is_bottom, r - h, r - (h + bc(walls.hole_depth()))));
    const R3 n = select(is_cyl, n_c, nb);
    const R3 nm = select(is_cyl, n_m, nb);
    // The overlap's acceleration from sliding along the curved wall (zero on a plane).
    const R3 axis = bc3(walls.axis_dir());
    const R3 vt = v - dot(v, n) * n - dot(v, axis) * axis;
    const R curve = select(is_cyl, (bc(1.0) / rho_c) * dot(vt, vt), zero);

    R3 jtot, xi0, jprev;
    jtot = load_field(b, &BeadState::jtot, unused);
    xi0 = load_field(p, &WallSlot::xi, unused);
    jprev = load_field(p, &WallSlot::j_prev, unused);
    const R3 ai = bc3(s.g) + inv_m_dt * (jtot - jprev);

    // NormalPropagator::step, in contact over the whole step.
    const R vn = dot(v, n);
    const R d0 = overlap, v0 = neg(vn), bn = neg(dot(ai, n)) + curve;
    const R eq = bn * bc(s.inv_w0sq), y0 = d0 - eq;
    const R d1 = fused::fma(bc(s.phi[1]), v0, fused::fma(bc(s.phi[0]), y0, eq));
    const Mask common = geometry & (d0 >= zero) & (d1 >= zero);
    const unsigned common_bits = bits(common), scalar_bits = ~common_bits & 0xFu;
    if (!common_bits) return kScalarLanes;  // every lane to the scalar code
    const R v1 = fused::fma(bc(s.phi[3]), v0, bc(s.phi[2]) * y0);
    const R j_per_m = fused::fma(bn, bc(dt), v0) - v1;
    const R p_per_m = fused::fma(bc(0.5) * bn * bc(dt), bc(dt), fused::fma(v0, bc(dt), d0)) - d1;

    const R meff = lanes(s.mass[p[0]->i], s.mass[p[1]->i], s.mass[p[2]->i], s.mass[p[3]->i]);
    const R Jn = meff * j_per_m, Pn = meff * p_per_m;
    R3 ft = zero3, xi = xi0;  // without friction the spring stays as it is
    if (s.mu > 0.0) {
        R fixed;
        const R3 w = load_field(b, &BeadState::w, fixed);
        const R3 u = v - cross(r * w, n);
        ft = tangential_force({dt, s.inv_dt, s.mu, s.kt_per_m, s.gt_per_m}, xi, {n, n, bc(1.0), bc(1.0), vn}, u,
                              meff, Jn);
    }
    const R3 Jv = Jn * nm + bc(dt) * ft;
    const R3 Pv = Pn * nm + bc(0.5 * dt * dt) * ft;
    const R3 Ti = (neg(r) * bc(dt)) * cross(n, ft);
    const R ovr = overlap / r;

    // Touching lanes take the new history; scalar lanes keep theirs.
    store_field(p, &WallSlot::xi, select(common, xi, xi0), zero);
    store_field(p, &WallSlot::j_prev, select(common, Jv, jprev), zero);
    __m256d J4[4] = {Jv.x.v, Jv.y.v, Jv.z.v, select(common, ovr, bc(-1.0)).v};
    __m256d P4[4] = {Pv.x.v, Pv.y.v, Pv.z.v, zero.v};
    __m256d T4[4] = {Ti.x.v, Ti.y.v, Ti.z.v, zero.v};
    transpose(J4[0], J4[1], J4[2], J4[3]);
    transpose(P4[0], P4[1], P4[2], P4[3]);
    transpose(T4[0], T4[1], T4[2], T4[3]);
    if (acc && !scalar_bits) {
        // engine.cpp's wall sum, lane by lane in order (lanes may share a bead).
        for (int l = 0; l < 4; ++l) {
            BeadSum& a = acc[p[l]->i];
            _mm256_store_pd(a.J.data(), _mm256_add_pd(_mm256_load_pd(a.J.data()), J4[l]));
            _mm256_store_pd(a.P.data(), _mm256_add_pd(_mm256_load_pd(a.P.data()), P4[l]));
            _mm256_store_pd(a.T.data(), _mm256_add_pd(_mm256_load_pd(a.T.data()), T4[l]));
        }
    } else {
        for (int l = 0; l < 4; ++l) {
            Impulse& im = *out[l];
            _mm256_store_pd(im.J.data(), J4[l]), _mm256_store_pd(im.P.data(), P4[l]);
            _mm256_store_pd(im.Ti.data(), T4[l]), _mm256_store_pd(im.Tj.data(), zero.v);
        }
    }
    if (!scalar_bits) {
        double ovl[4];
        _mm256_storeu_pd(ovl, ovr.v);
        for (int l = 0; l < 4; ++l) max_ov = std::max(max_ov, ovl[l]);
    }
    return common_bits | (scalar_bits << 4);
}

#else

unsigned wall_impulses4(const WallKernelState&, WallSlot* const*, Impulse* const*, BeadSum*, double&) { return 0xF0u; }

#endif

}  // namespace tomodem::dem
