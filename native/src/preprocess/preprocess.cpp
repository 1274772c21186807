// The preprocessing chain and the container wall detection; see
// tomodem/preprocess.hpp.
#include <algorithm>
#include <array>
#include <tuple>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "preprocess/components.hpp"
#include "tomodem/preprocess.hpp"

namespace tomodem {

namespace {

double median_of(std::vector<double> v) {
    if (v.empty()) return 0.0;
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
}

struct Circle {
    double cx = 0, cy = 0, r = 0, rms = 0;
    bool ok = false;
};

// Algebraic (Kasa) circle fit, then twice refitted without points beyond 3 rms.
Circle fit_circle(std::vector<std::array<double, 2>> pts) {
    Circle c;
    for (int round = 0; round < 3; ++round) {
        if (pts.size() < 10) return c;
        // Solve [x y 1] [a b e]^T = x^2 + y^2 in least squares (normal equations).
        double M[3][3] = {}, rhs[3] = {};
        for (const auto& p : pts) {
            const double row[3] = {p[0], p[1], 1.0}, t = p[0] * p[0] + p[1] * p[1];
            for (int a = 0; a < 3; ++a) {
                rhs[a] += row[a] * t;
                for (int b = 0; b < 3; ++b) M[a][b] += row[a] * row[b];
            }
        }
        // Cramer's rule on the 3x3 system.
        auto det3 = [](double m[3][3]) {
            return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                   m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
        };
        const double D = det3(M);
        if (std::abs(D) < 1e-12) return c;
        double sol[3];
        for (int col = 0; col < 3; ++col) {
            double T[3][3];
            for (int a = 0; a < 3; ++a)
                for (int b = 0; b < 3; ++b) T[a][b] = b == col ? rhs[a] : M[a][b];
            sol[col] = det3(T) / D;
        }
        c.cx = sol[0] / 2;
        c.cy = sol[1] / 2;
        const double r2 = sol[2] + c.cx * c.cx + c.cy * c.cy;
        if (!(r2 > 0)) return c;
        c.r = std::sqrt(r2);
        double ss = 0;
        for (const auto& p : pts) {
            const double e = std::hypot(p[0] - c.cx, p[1] - c.cy) - c.r;
            ss += e * e;
        }
        c.rms = std::sqrt(ss / double(pts.size()));
        c.ok = true;
        std::vector<std::array<double, 2>> kept;
        for (const auto& p : pts)
            if (std::abs(std::hypot(p[0] - c.cx, p[1] - c.cy) - c.r) <= 3 * c.rms + 0.5) kept.push_back(p);
        if (kept.size() == pts.size()) break;
        pts = std::move(kept);
    }
    return c;
}

// Wall in one z-averaged image: ring centre and inner radius, or ok = false.
struct RingFit {
    bool ok = false;
    double cx = 0, cy = 0, r_inner = 0, level = 0, rms = 0;
};

RingFit fit_ring(const std::vector<float>& M, std::size_t nx, std::size_t ny) {
    RingFit out;
    // Interior level: median over the central disk (a quarter of the field).
    const double cx0 = nx / 2.0, cy0 = ny / 2.0, rc = std::min(nx, ny) / 4.0;
    std::vector<double> centre, all;
    for (std::size_t j = 0; j < ny; ++j)
        for (std::size_t i = 0; i < nx; ++i) {
            const double v = M[j * nx + i];
            all.push_back(v);
            if (std::hypot(i + 0.5 - cx0, j + 0.5 - cy0) < rc) centre.push_back(v);
        }
    if (centre.size() < 20) return out;
    const double m_int = median_of(centre);
    std::vector<double> dev;
    for (double v : centre) dev.push_back(std::abs(v - m_int));
    const double sd_int = 1.4826 * median_of(dev);
    std::sort(all.begin(), all.end());
    const double top = all[static_cast<std::size_t>(0.995 * double(all.size() - 1))];
    if (!(top - m_int > std::max(4.0 * sd_int, 1e-6))) return out;
    const double t = m_int + 0.5 * (top - m_int);
    // Inner edge of the bright ring: bright pixels whose neighbour towards the
    // centre is not bright (the wall may fill the corners of the field).
    auto inner_edge = [&](double ccx, double ccy) {
        std::vector<std::array<double, 2>> pts;
        for (std::size_t j = 1; j + 1 < ny; ++j)
            for (std::size_t i = 1; i + 1 < nx; ++i) {
                if (!(M[j * nx + i] > t)) continue;
                const double dx = ccx - (i + 0.5), dy = ccy - (j + 0.5);
                const std::size_t ii = std::abs(dx) >= std::abs(dy) ? (dx > 0 ? i + 1 : i - 1) : i;
                const std::size_t jj = std::abs(dx) >= std::abs(dy) ? j : (dy > 0 ? j + 1 : j - 1);
                if (!(M[jj * nx + ii] > t)) pts.push_back({i + 0.5, j + 0.5});
            }
        return pts;
    };
    std::vector<std::array<double, 2>> pts = inner_edge(cx0, cy0);
    Circle c = fit_circle(pts);
    if (c.ok) {
        pts = inner_edge(c.cx, c.cy);
        c = fit_circle(pts);
    }
    if (!c.ok || c.r < 0.25 * std::min(nx, ny) || c.rms > 0.05 * c.r + 2.0) return out;
    // Angular coverage: a wall is a ring, not a few bright spots.
    std::vector<int> bins(36, 0);
    for (const auto& p : pts) {
        if (std::abs(std::hypot(p[0] - c.cx, p[1] - c.cy) - c.r) > 3 * c.rms + 1) continue;
        const double a = std::atan2(p[1] - c.cy, p[0] - c.cx);
        bins[std::min(35, static_cast<int>((a + std::numbers::pi) / (2 * std::numbers::pi) * 36))]++;
    }
    if (std::count_if(bins.begin(), bins.end(), [](int b) { return b > 0; }) < 27) return out;
    // Radial profile (half-voxel bins): inner edge where it falls half way from
    // the wall peak to the interior level, searching inwards from the peak.
    const int nbins = static_cast<int>(2 * (c.r + 6 * c.rms + 10));
    std::vector<double> sum(nbins, 0), cnt(nbins, 0);
    for (std::size_t j = 0; j < ny; ++j)
        for (std::size_t i = 0; i < nx; ++i) {
            const int b = static_cast<int>(2 * std::hypot(i + 0.5 - c.cx, j + 0.5 - c.cy));
            if (b < nbins) sum[b] += M[j * nx + i], cnt[b] += 1;
        }
    auto prof = [&](int b) { return cnt[b] > 0 ? sum[b] / cnt[b] : m_int; };
    int peak = static_cast<int>(2 * c.r);
    for (int b = static_cast<int>(2 * (c.r - 3 * c.rms - 2)); b < nbins; ++b) {
        if (b >= 0 && cnt[b] > 0 && prof(b) > prof(peak)) peak = b;
    }
    const double half = 0.5 * (prof(peak) + m_int);
    int b = peak;
    while (b > 0 && prof(b - 1) > half) --b;
    if (b <= 0) return out;
    // Linear interpolation between bins b-1 (below half) and b.
    const double p0 = prof(b - 1), p1 = prof(b);
    const double frac = p1 != p0 ? (half - p0) / (p1 - p0) : 0.5;
    out.r_inner = 0.5 * (b - 1 + 0.5 + frac);
    out.cx = c.cx;
    out.cy = c.cy;
    out.level = prof(peak);
    out.rms = c.rms;
    out.ok = true;
    return out;
}

}  // namespace

WallEstimate detect_wall(const Volume<float>& sm) {
    WallEstimate w;
    const Dims d = sm.dims();
    if (d.nx < 16 || d.ny < 16 || d.nz == 0) return w;
    const std::size_t chunks = std::clamp<std::size_t>(d.nz / 16, 1, 8);
    std::vector<double> ks, xs, ys, rs, levels, rms;
    for (std::size_t c = 0; c < chunks; ++c) {
        const std::size_t k0 = c * d.nz / chunks, k1 = (c + 1) * d.nz / chunks;
        std::vector<float> M(d.slice(), 0.0f);
        for (std::size_t k = k0; k < k1; ++k) {
            const float* s = sm.slice(k);
            for (std::size_t p = 0; p < d.slice(); ++p) M[p] += s[p];
        }
        for (auto& v : M) v /= float(k1 - k0);
        const RingFit f = fit_ring(M, d.nx, d.ny);
        if (!f.ok) continue;
        ks.push_back(0.5 * double(k0 + k1) - 0.5);
        xs.push_back(f.cx);
        ys.push_back(f.cy);
        rs.push_back(f.r_inner);
        levels.push_back(f.level);
        rms.push_back(f.rms);
    }
    // A wall must show in most chunks.
    if (ks.empty() || ks.size() * 2 < chunks) return w;
    w.found = true;
    w.inner_radius_vox = median_of(rs);
    w.wall_level = median_of(levels);
    w.rms_vox = median_of(rms);
    if (ks.size() == 1) {
        w.cx0 = xs[0];
        w.cy0 = ys[0];
        return w;
    }
    // Least-squares lines cx(k), cy(k): the tilted axis.
    double mk = 0, mx = 0, my = 0;
    for (std::size_t i = 0; i < ks.size(); ++i) mk += ks[i], mx += xs[i], my += ys[i];
    mk /= ks.size(), mx /= ks.size(), my /= ks.size();
    double skk = 0, skx = 0, sky = 0;
    for (std::size_t i = 0; i < ks.size(); ++i) {
        skk += (ks[i] - mk) * (ks[i] - mk);
        skx += (ks[i] - mk) * (xs[i] - mx);
        sky += (ks[i] - mk) * (ys[i] - my);
    }
    w.dcx_dk = skk > 0 ? skx / skk : 0;
    w.dcy_dk = skk > 0 ? sky / skk : 0;
    w.cx0 = mx - w.dcx_dk * mk;
    w.cy0 = my - w.dcy_dk * mk;
    return w;
}

Container wall_to_container(const WallEstimate& w, const Spacing& s, std::size_t nz) {
    Container c;
    // Voxel coordinates have pixel edges on integers, as micrometres do.
    c.axis_point_um = {w.cx(0) * s.x, w.cy(0) * s.y, 0.5 * s.z};
    double dx = w.dcx_dk * s.x, dy = w.dcy_dk * s.y, dz = s.z;
    const double n = std::sqrt(dx * dx + dy * dy + dz * dz);
    c.axis_dir = {dx / n, dy / n, dz / n};
    c.radius_um = w.inner_radius_vox * std::min(s.x, s.y);
    c.bottom_point_um = {c.axis_point_um[0], c.axis_point_um[1], 0.0};
    c.source = "image";
    c.rms_residual_um = w.rms_vox * std::min(s.x, s.y);
    (void)nz;
    return c;
}

namespace {

// 1 where a voxel centre lies inside the container, less the margin.
std::vector<uint8_t> container_mask(const Dims& d, const Spacing& s, const Container& c, double margin_um,
                                    bool use_bottom) {
    std::vector<uint8_t> in(d.count(), 0);
    const auto& a = c.axis_point_um;
    const auto& u = c.axis_dir;
    const auto hc = c.hole_center();
    const auto& nrm = c.bottom_normal;
    const double R = c.radius_um - margin_um;
    const double Rh = c.hole_radius_um - margin_um;
#pragma omp parallel for schedule(static)
    for (std::ptrdiff_t k = 0; k < static_cast<std::ptrdiff_t>(d.nz); ++k)
        for (std::size_t j = 0; j < d.ny; ++j)
            for (std::size_t i = 0; i < d.nx; ++i) {
                const double p[3] = {(i + 0.5) * s.x, (j + 0.5) * s.y, (k + 0.5) * s.z};
                const double q[3] = {p[0] - a[0], p[1] - a[1], p[2] - a[2]};
                const double t = q[0] * u[0] + q[1] * u[1] + q[2] * u[2];
                const double r2 = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] - t * t;
                bool inside = R > 0 && r2 < R * R;
                if (inside && use_bottom) {
                    // Above the bottom plane, or in the hole tube down to the shutter.
                    const double h = (p[0] - c.bottom_point_um[0]) * nrm[0] + (p[1] - c.bottom_point_um[1]) * nrm[1] +
                                     (p[2] - c.bottom_point_um[2]) * nrm[2];
                    if (h < margin_um) {
                        const double e[3] = {p[0] - hc[0], p[1] - hc[1], p[2] - hc[2]};
                        const double th = e[0] * nrm[0] + e[1] * nrm[1] + e[2] * nrm[2];
                        const double rh2 = e[0] * e[0] + e[1] * e[1] + e[2] * e[2] - th * th;
                        inside = Rh > 0 && rh2 < Rh * Rh && h > -c.hole_depth_um + margin_um;
                    }
                }
                in[d.nx * (j + d.ny * k) + i] = inside ? 1 : 0;
            }
    return in;
}

std::vector<float> sample_inside(const Volume<float>& v, const std::vector<uint8_t>* inside, std::size_t k0,
                                 std::size_t k1, std::size_t max_samples) {
    const std::size_t n = (k1 - k0) * v.dims().slice();
    const std::size_t step = std::max<std::size_t>(1, n / max_samples);
    std::vector<float> out;
    out.reserve(n / step + 1);
    const std::size_t base = k0 * v.dims().slice();
    for (std::size_t p = 0; p < n; p += step) {
        if (inside && !(*inside)[base + p]) continue;
        out.push_back(v.data()[base + p]);
    }
    return out;
}

// Standard deviation that the denoiser leaves of white noise of sd sigma_n:
// measured by filtering a synthetic noise block, so it holds for every method.
double residual_noise(DenoiseMethod m, double sigma_um, double sigma_n, const Spacing& s) {
    if (sigma_n <= 0) return 0.0;
    const std::size_t n = 40;
    Volume<float> v(Dims{n, n, n}, s);
    std::uint64_t x = 0x9E3779B97F4A7C15ull;
    for (auto& f : v.values()) {
        // Sum of 4 uniforms (Irwin-Hall), scaled to unit variance: enough for a variance.
        double acc = 0;
        for (int t = 0; t < 4; ++t) {
            x ^= x << 13, x ^= x >> 7, x ^= x << 17;
            acc += double(x >> 11) / 9007199254740992.0 - 0.5;
        }
        f = static_cast<float>(acc * std::sqrt(3.0) * sigma_n);
    }
    const Volume<float> o = denoise(v, m, sigma_um, sigma_n);
    double ss = 0, sum = 0;
    std::size_t cnt = 0;
    for (std::size_t k = 14; k < 26; ++k)
        for (std::size_t j = 14; j < 26; ++j)
            for (std::size_t i = 14; i < 26; ++i) sum += o(i, j, k), ss += double(o(i, j, k)) * o(i, j, k), ++cnt;
    const double mean = sum / cnt;
    return std::sqrt(std::max(0.0, ss / cnt - mean * mean));
}

// Two phases are real when their means are well apart compared with the noise
// the denoiser leaves (a unimodal histogram split at its mean gives 1.6 sd).
void judge_phases(TwoPhaseLevels& L, double residual) {
    L.bimodal = L.glass_fraction > 0.002 && L.glass_fraction < 0.998 &&
                (L.glass_level - L.void_level) > std::max(3.5 * residual, 1e-9) && L.separation > 2.0;
}

// Calls f(q) for each of the up to 6 face neighbours q of voxel index p.
template <class F>
void for_each_face_neighbour(const Dims& d, std::size_t p, F&& f) {
    const std::size_t sy = d.nx, sz = d.slice();
    const std::size_t i = p % d.nx, j = (p / d.nx) % d.ny, k = p / sz;
    if (i > 0) f(p - 1);
    if (i + 1 < d.nx) f(p + 1);
    if (j > 0) f(p - sy);
    if (j + 1 < d.ny) f(p + sy);
    if (k > 0) f(p - sz);
    if (k + 1 < d.nz) f(p + sz);
}

// Sets every voxel within margin voxels (a cube, half-width margin) of a set
// one: a separable max filter, along each axis in turn (the OR of shifted
// copies of the rows, then of rows, then of slices).
void grow_cube(std::vector<uint8_t>& bright, const Dims& d, int margin) {
    if (margin <= 0) return;
    const auto nz = static_cast<std::ptrdiff_t>(d.nz);
    const std::size_t nx = d.nx, ny = d.ny, sz = d.slice();
    const std::size_t m = static_cast<std::size_t>(margin);
    std::vector<uint8_t> out(bright.size(), 0);
#pragma omp parallel for schedule(static)
    for (std::ptrdiff_t k = 0; k < nz; ++k)
        for (std::size_t j = 0; j < ny; ++j) {
            const uint8_t* in = &bright[std::size_t(k) * sz + j * nx];
            uint8_t* o = &out[std::size_t(k) * sz + j * nx];
            for (std::size_t i = 0; i < nx; ++i) {
                const std::size_t lo = i >= m ? i - m : 0, hi = std::min(nx - 1, i + m);
                uint8_t v = 0;
                for (std::size_t t = lo; t <= hi; ++t) v |= in[t];
                o[i] = v;
            }
        }
    bright.swap(out);
#pragma omp parallel for schedule(static)
    for (std::ptrdiff_t k = 0; k < nz; ++k)
        for (std::size_t j = 0; j < ny; ++j) {
            const std::size_t lo = j >= m ? j - m : 0, hi = std::min(ny - 1, j + m);
            uint8_t* o = &out[std::size_t(k) * sz + j * nx];
            std::fill(o, o + nx, uint8_t{0});
            for (std::size_t t = lo; t <= hi; ++t) {
                const uint8_t* in = &bright[std::size_t(k) * sz + t * nx];
                for (std::size_t i = 0; i < nx; ++i) o[i] |= in[i];
            }
        }
    bright.swap(out);
#pragma omp parallel for schedule(static)
    for (std::ptrdiff_t k = 0; k < nz; ++k) {
        const std::size_t kk = std::size_t(k), lo = kk >= m ? kk - m : 0, hi = std::min(d.nz - 1, kk + m);
        uint8_t* o = &out[kk * sz];
        std::fill(o, o + sz, uint8_t{0});
        for (std::size_t t = lo; t <= hi; ++t) {
            const uint8_t* in = &bright[t * sz];
            for (std::size_t p = 0; p < sz; ++p) o[p] |= in[p];
        }
    }
    bright.swap(out);
}

// The bottom plate's body (PreprocessReport::plate_slice_begin, ...): the
// slices whose inside is mostly the plate, their median above glass +
// (level - glass) / 2 (a slice of beads and air has its median between air
// and glass), and the hole in them: the radius about the wall's axis out to
// which the slices' median by ring of one voxel stays under that test.
void find_plate_body(const Volume<float>& sm, const std::vector<uint8_t>& inside, double level, double glass,
                     PreprocessReport& rep) {
    const Dims d = sm.dims();
    const Spacing s = sm.spacing();
    const double test = glass + 0.5 * (level - glass);
    std::size_t lo = d.nz, hi = 0;
    for (std::size_t k = 0; k < d.nz; ++k) {
        // About 2000 voxels a slice: the median then moves by a fraction of
        // a gray, against the test's margin of 10 and more (20,000 cost
        // `medium` at 1/2 20 ms, serial).
        std::vector<float> v = sample_inside(sm, &inside, k, k + 1, 2000);
        if (v.size() < 100) continue;
        std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(v.size() / 2), v.end());
        if (v[v.size() / 2] > test) lo = std::min(lo, k), hi = k + 1;
    }
    if (hi <= lo) return;
    // Rings of one voxel about the axis, over the plate's slices.
    const double vox = std::min(s.x, s.y);
    std::vector<std::vector<float>> ring(static_cast<std::size_t>(rep.wall.inner_radius_vox * s.x / vox) + 2);
    // A slice in from either end: the top slice holds the beads' bottoms.
    const std::size_t k0 = hi - lo > 2 ? lo + 1 : lo, k1 = hi - lo > 2 ? hi - 1 : hi;
    const std::size_t kstep = std::max<std::size_t>(1, (k1 - k0) / 16);
    for (std::size_t k = k0; k < k1; k += kstep) {
        const double cx = rep.wall.cx(double(k)), cy = rep.wall.cy(double(k));
        const float* S = sm.slice(k);
        const uint8_t* in = inside.data() + k * d.slice();
        for (std::size_t j = 0; j < d.ny; ++j)
            for (std::size_t i = 0; i < d.nx; ++i) {
                if (!in[j * d.nx + i]) continue;
                const double r = std::hypot((double(i) + 0.5 - cx) * s.x, (double(j) + 0.5 - cy) * s.y) / vox;
                const auto b = static_cast<std::size_t>(r);
                if (b < ring.size()) ring[b].push_back(S[j * d.nx + i]);
            }
    }
    std::size_t b = 0;
    for (; b < ring.size(); ++b) {
        if (ring[b].size() < 8) continue;
        std::nth_element(ring[b].begin(), ring[b].begin() + std::ptrdiff_t(ring[b].size() / 2), ring[b].end());
        if (ring[b][ring[b].size() / 2] > test) break;
    }
    rep.plate_slice_begin = lo, rep.plate_slice_end = hi;
    rep.plate_hole_radius_um = double(b) * vox;
}

// Voxels at least as bright as half way from the interior to the wall, grown
// by margin voxels, that belong to the container: the grown bright regions
// connected to the excluded outside (the plate, the hole tube; a plate barely
// above the level is fragmented, the growth joins it). Grown bright blobs
// wholly inside (splashes, often lying on a bead) stay: the threshold makes
// them glass and the small-component removal takes those in the air.
// Excluding them with the margin deleted whole beads (5 of the 7 missed on
// `medium`).
// Returns the bright voxels left inside (1), the cores of splashes.
std::vector<uint8_t> exclude_bright(const Volume<float>& sm, std::vector<uint8_t>& inside, float level, int margin) {
    const Dims d = sm.dims();
    const auto nz = static_cast<std::ptrdiff_t>(d.nz);
    const std::size_t nx = d.nx, sz = d.slice();
    std::vector<uint8_t> bright(d.count(), 0);
    const float* S = sm.data();
#pragma omp parallel for schedule(static)
    for (std::ptrdiff_t k = 0; k < nz; ++k)
        for (std::size_t p = std::size_t(k) * sz; p < std::size_t(k + 1) * sz; ++p) bright[p] = S[p] >= level;
    std::vector<uint8_t> core = bright;
    grow_cube(bright, d, margin);
    // The grown bright inside components (6-connected) with a voxel next to
    // the outside leave the inside.
    const uint8_t* B = bright.data();
    uint8_t* I = inside.data();
    const Components c = label_components(
        d, [B, I](std::size_t p) { return B[p] != 0 && I[p] != 0; }, [I](std::size_t q) { return I[q] == 0; }, false);
    set_components(I, nx, c, 0, [](std::uint64_t, bool open) { return open; });
#pragma omp parallel for schedule(static)
    for (std::ptrdiff_t k = 0; k < nz; ++k)
        for (std::size_t p = std::size_t(k) * sz; p < std::size_t(k + 1) * sz; ++p) core[p] = core[p] && inside[p];
    return core;
}

// Of what the bright exclusion took (taken: 2 on a bright core, 1 on its
// growth), the growth of its cores of 4 voxels or more where it makes a piece
// of at most max_voxels: a splash at the wall with what lies under it (1).
// The plate and the hole tube make far larger pieces; the wall's fringe
// leaves cores of 1-3 voxels, whose growth at 1/2 scale joined `medium`'s
// splashes at the wall to the plate.
std::vector<uint8_t> wall_splashes(const std::vector<uint8_t>& taken, const Dims& d, int margin, double max_voxels) {
    std::vector<uint8_t> out(taken.size(), 0);
    {
        const Components c = label_components(
            d, [&](std::size_t p) { return taken[p] == 2; }, [](std::size_t) { return false; }, false);
        set_components(out.data(), d.nx, c, 1, [](std::uint64_t size, bool) { return size >= 4; });
    }
    grow_cube(out, d, margin);
    for (std::size_t p = 0; p < out.size(); ++p) out[p] = out[p] && taken[p];
    const Components c = label_components(
        d, [&](std::size_t p) { return out[p] != 0; }, [](std::size_t) { return false; }, false);
    set_components(out.data(), d.nx, c, 0, [&](std::uint64_t size, bool) { return double(size) > max_voxels; });
    return out;
}

// Glass components (6-connected) of at most max_voxels that hold a splash
// core: a splash in the air, which the threshold makes a bead-sized blob.
// Beads touch their neighbours, so a bead with a splash on it lies in a
// component far larger than one bead and stays. Returns {removed, voxels}.
std::pair<std::uint64_t, std::uint64_t> remove_bright_specks(Volume<uint8_t>& binary, const std::vector<uint8_t>& core,
                                                             std::uint64_t max_voxels) {
    const Dims d = binary.dims();
    std::vector<uint8_t> seen(d.count(), 0);
    std::vector<std::size_t> comp;
    std::uint64_t removed = 0, voxels = 0;
    uint8_t* B = binary.data();
    for (std::size_t p0 = 0; p0 < d.count(); ++p0) {
        if (!core[p0] || !B[p0] || seen[p0]) continue;
        // seen: 2 = this search, 1 = an earlier one (removed, or part of a big
        // component: meeting it makes this one big too).
        comp.assign(1, p0);
        seen[p0] = 2;
        bool big = false;
        for (std::size_t h = 0; h < comp.size() && !big; ++h) {
            for_each_face_neighbour(d, comp[h], [&](std::size_t q) {
                if (!B[q]) return;
                if (seen[q] == 1) big = true;
                else if (seen[q] == 0) seen[q] = 2, comp.push_back(q);
            });
            big = comp.size() > max_voxels;
        }
        for (std::size_t p : comp) seen[p] = 1;
        if (big) continue;
        for (std::size_t p : comp) B[p] = 0;
        ++removed;
        voxels += comp.size();
    }
    return {removed, voxels};
}

}  // namespace

PreprocessResult preprocess(const Volume<float>& gray, const PreprocessOptions& opt, const Progress& progress) {
    const Dims d = gray.dims();
    const Spacing s = gray.spacing();
    if (d.count() == 0) throw InvalidInput("preprocess: the image is empty (0 voxels)");
    const double vox = std::min({s.x, s.y, s.z});
    PreprocessResult res;
    PreprocessReport& rep = res.report;
    for (float x : gray.values()) {
        if (!std::isfinite(x)) throw InvalidInput("preprocess: the image holds a non-finite voxel value");
    }

    rep.noise_sigma = opt.noise_sigma >= 0 ? opt.noise_sigma : estimate_noise_sigma(gray);
    rep.denoise = opt.denoise;
    if (opt.block_mean < 1) throw InvalidInput("preprocess: block_mean must be at least 1, got " + std::to_string(opt.block_mean));
    // A K^3 block mean smooths like a Gaussian of K v / sqrt(12) per axis (v
    // the scan voxel); the width that tops it up to one scan voxel keeps the
    // necks between touching beads of 5 detection voxels open. Measured at
    // K = 2 (detected / 1000 after refinement, medium seeds 1 and 2, and of
    // 300 on small): 20 um 992 / 979 / 299, 22.5 um 993 / 990 / 299, 25 um
    // 991 / 994 / 299, 27.5 um 989 / 995 / 292, and the noise rule's 55 um
    // (one detection voxel) 891 / 871 / 280: it fuses pairs.
    const bool blocked = opt.block_mean > 1 && opt.sigma_um < 0;
    const double scan_vox = vox / opt.block_mean;
    const double s_block = std::max(0.35 * vox, scan_vox * std::sqrt(std::max(0.0, 1.0 - opt.block_mean * opt.block_mean / 12.0)));
    // Unblocked, the first width is the noise rule's floor (one voxel): at the
    // paper's noise the rule below ends there, and the image is then smoothed
    // once, not twice (medium: 0.3 s of CPU).
    const double s0 = opt.sigma_um >= 0 ? opt.sigma_um : blocked ? s_block : 1.0 * vox;
    Volume<float> sm;
    // The smoothed image at width sigma, and the two phases' levels in it.
    auto smooth = [&](double sigma) {
        sm = denoise(gray, opt.denoise, sigma, rep.noise_sigma);
        rep.sigma_um = sigma;
        rep.levels = isodata_levels(sample_inside(sm, nullptr, 0, d.nz, 4000000));
        judge_phases(rep.levels, residual_noise(opt.denoise, sigma, rep.noise_sigma, s));
    };
    smooth(s0);
    progress.report(0.2);
    if (opt.sigma_um < 0 && !blocked && opt.denoise != DenoiseMethod::None) {
        // Width that leaves a residual noise of a tenth of the contrast: the
        // noise of a 3D Gaussian mean falls as (4 pi)^(3/4) sigma^(3/2). An
        // image without two phases has no contrast to go by: 1.2 voxels.
        double s1 = 1.2 * vox;
        if (rep.levels.bimodal) {
            const double c = rep.levels.glass_level - rep.levels.void_level;
            const double want = std::pow(12.0 * rep.noise_sigma / (std::pow(4 * std::numbers::pi, 0.75) * c), 2.0 / 3.0);
            s1 = std::clamp(want, 1.0, 3.0) * vox;
        }
        if (std::abs(s1 - s0) > 0.15 * vox) smooth(s1);
    }
    progress.report(0.4);

    // Container: given, detected, or none.
    std::vector<uint8_t> inside, splash_core, bright_taken;
    int bright_margin = 0;
    rep.wall_margin_um = opt.wall_margin_um >= 0 ? opt.wall_margin_um : 2.0 * rep.sigma_um + vox;
    if (opt.container) {
        rep.container_given = true;
        inside = container_mask(d, s, *opt.container, rep.wall_margin_um, true);
    } else if (opt.exclude_wall) {
        rep.wall = detect_wall(sm);
        if (rep.wall.found) {
            inside = container_mask(d, s, wall_to_container(rep.wall, s, d.nz), rep.wall_margin_um, false);
            // The bottom plate and the hole tube are as bright as the wall.
            const auto L = isodata_levels(sample_inside(sm, &inside, 0, d.nz, 4000000));
            const double level = 0.5 * (std::max(L.glass_level, L.threshold) + rep.wall.wall_level);
            if (rep.wall.wall_level > L.glass_level) {
                find_plate_body(sm, inside, level, std::max(L.glass_level, L.threshold), rep);
                // What the exclusion takes: the splashes at the wall among it
                // go to the splash mask (wall_splashes below) and, with
                // keep_bright_glass, its glass above the plate to the recovery
                // of missed beads.
                if (opt.keep_bright_glass || opt.splash_mask) bright_taken = inside;
                bright_margin = static_cast<int>(std::ceil(rep.wall_margin_um / vox));
                splash_core = exclude_bright(sm, inside, static_cast<float>(level), bright_margin);
                // bright_taken: where the exclusion took the voxel, 2 on a
                // bright core, 1 on its growth.
                const float* S = sm.data();
                for (std::size_t p = 0; p < bright_taken.size(); ++p)
                    bright_taken[p] = bright_taken[p] && !inside[p] ? (S[p] >= float(level) ? 2 : 1) : 0;
                rep.bright_level = level;
            }
        }
    }
    const std::vector<uint8_t>* in = inside.empty() ? nullptr : &inside;
    const double resid = residual_noise(opt.denoise, rep.sigma_um, rep.noise_sigma, s);
    if (in) rep.levels = isodata_levels(sample_inside(sm, in, 0, d.nz, 4000000));
    judge_phases(rep.levels, resid);
    rep.residual_noise = resid;
    rep.inside_voxels = in ? std::count(inside.begin(), inside.end(), uint8_t{1}) : d.count();
    progress.report(0.5);

    // Threshold per slice.
    rep.threshold_per_slice.assign(d.nz, rep.levels.threshold);
    if (std::isfinite(opt.threshold)) {
        rep.threshold_overridden = true;
        rep.threshold_per_slice.assign(d.nz, opt.threshold);
    } else if (!rep.levels.bimodal) {
        rep.notes.push_back("the image shows one phase only (no glass/air contrast found): no beads");
        rep.threshold_per_slice.assign(d.nz, std::numeric_limits<double>::infinity());
    } else {
        const double layer_slices = opt.layer_um >= 0 ? opt.layer_um / s.z
                                                      : std::max(24.0, double(d.nz) / 16.0);
        rep.layer_um = layer_slices * s.z;
        if (layer_slices >= 1 && layer_slices < d.nz) {
            const auto nl = static_cast<std::size_t>(std::ceil(double(d.nz) / layer_slices));
            std::vector<double> centre(nl), thr(nl, std::numeric_limits<double>::quiet_NaN());
            for (std::size_t l = 0; l < nl; ++l) {
                const std::size_t k0 = static_cast<std::size_t>(l * double(d.nz) / nl);
                const std::size_t k1 = static_cast<std::size_t>((l + 1) * double(d.nz) / nl);
                centre[l] = 0.5 * double(k0 + k1) - 0.5;
                auto L = isodata_levels(sample_inside(sm, in, k0, k1, 1000000));
                judge_phases(L, resid);
                if (L.bimodal) thr[l] = L.threshold;
            }
            // Layers without two phases take their neighbours' threshold.
            std::vector<std::size_t> valid;
            for (std::size_t l = 0; l < nl; ++l)
                if (std::isfinite(thr[l])) valid.push_back(l);
            if (!valid.empty()) {
                for (std::size_t k = 0; k < d.nz; ++k) {
                    const double kk = double(k);
                    std::size_t hi = 0;
                    while (hi < valid.size() && centre[valid[hi]] < kk) ++hi;
                    double t;
                    if (hi == 0) t = thr[valid.front()];
                    else if (hi == valid.size()) t = thr[valid.back()];
                    else {
                        const std::size_t a = valid[hi - 1], b = valid[hi];
                        const double f = (kk - centre[a]) / (centre[b] - centre[a]);
                        t = thr[a] + f * (thr[b] - thr[a]);
                    }
                    rep.threshold_per_slice[k] = t;
                }
            }
        } else {
            rep.layer_um = 0;
        }
    }
    progress.report(0.6);

    res.binary = Volume<uint8_t>(d, s, 0);
    for (std::size_t k = 0; k < d.nz; ++k) {
        const float t = static_cast<float>(rep.threshold_per_slice[k]);
        const float* src = sm.slice(k);
        uint8_t* dst = res.binary.slice(k);
        const std::size_t base = k * d.slice();
        for (std::size_t p = 0; p < d.slice(); ++p) dst[p] = (src[p] > t && (!in || inside[base + p])) ? 255 : 0;
    }
    // The glass the exclusion took above the plate's body (its glass and the
    // hole tube's below it are no beads). The splashes at the wall alone
    // (wall_splashes below) left out the beads whose splash the exclusion's
    // growth joined to the wall through its fringe, or to the plate: 8 of the
    // 12 beads seeds 1-4 missed (`medium` seed 1's 115 on the plate, seed 3's
    // 50 on the second layer).
    const std::size_t above_plate = rep.plate_slice_end > rep.plate_slice_begin ? rep.plate_slice_end : 0;
    const auto taken_above = bright_taken.begin() + std::ptrdiff_t(std::min(bright_taken.size(), above_plate * d.slice()));
    if (opt.keep_bright_glass && std::any_of(taken_above, bright_taken.end(), [](uint8_t v) { return v != 0; })) {
        res.bright_glass = Volume<uint8_t>(d, s, 0);
        for (std::size_t k = above_plate; k < d.nz; ++k) {
            const float t = static_cast<float>(rep.threshold_per_slice[k]);
            const float* src = sm.slice(k);
            const uint8_t* taken = bright_taken.data() + k * d.slice();
            uint8_t* dst = res.bright_glass.slice(k);
            for (std::size_t p = 0; p < d.slice(); ++p) dst[p] = (src[p] > t && taken[p]) ? 255 : 0;
        }
    }

    sm = Volume<float>();
    progress.report(0.7);

    rep.opened_voxels = open_binary(res.binary, opt.open_radius_vox);
    progress.report(0.8);
    if (opt.bead_radius_um > 0) {
        rep.bead_radius_um = opt.bead_radius_um;
        rep.bead_radius_overridden = true;
    } else {
        // A bead fits in the image: caps the estimate when glass fills it.
        const double cap = 0.25 * std::min({d.nx * s.x, d.ny * s.y, d.nz * s.z});
        rep.bead_radius_um = std::min(estimate_bead_radius(res.binary), cap);
    }
    const double bead_vox = 4.0 / 3.0 * std::numbers::pi * std::pow(rep.bead_radius_um, 3) / (s.x * s.y * s.z);
    const auto min_vox = static_cast<std::uint64_t>(std::max(8.0, opt.min_object_fraction * bead_vox));
    std::tie(rep.splashes_removed, rep.splash_voxels) = remove_small_components(res.binary, min_vox);
    if (!splash_core.empty()) {
        const auto [n, v] = remove_bright_specks(res.binary, splash_core, static_cast<std::uint64_t>(1.5 * bead_vox));
        rep.splashes_removed += n;
        rep.splash_voxels += v;
        splash_core = std::vector<uint8_t>();
    }
    progress.report(0.9);
    if (opt.fill_bubbles) {
        std::vector<uint8_t> excluded;
        if (in) {
            excluded.resize(inside.size());
            for (std::size_t p = 0; p < inside.size(); ++p) excluded[p] = !inside[p];
        }
        std::tie(rep.bubbles_filled, rep.bubble_voxels) = fill_enclosed_air(
            res.binary, static_cast<std::uint64_t>(std::max(8.0, bead_vox)), in ? &excluded : nullptr);
    }
    rep.glass_voxels = std::count_if(res.binary.values().begin(), res.binary.values().end(), [](uint8_t v) { return v != 0; });
    if (opt.measure_rings && rep.levels.bimodal && rep.glass_voxels > 0)
        res.rings = estimate_rings(gray, res.binary, in, rep.levels, rep.threshold_per_slice);
    std::vector<uint8_t> splash_in;
    if (!bright_taken.empty() && opt.splash_mask && in) {
        const std::vector<uint8_t> splash_taken = wall_splashes(bright_taken, d, bright_margin, 2.0 * bead_vox);
        splash_in = inside;
        for (std::size_t p = 0; p < splash_in.size(); ++p) splash_in[p] |= splash_taken[p];
    }
    bright_taken = std::vector<uint8_t>();
    if (opt.splash_mask && rep.levels.bimodal && rep.glass_voxels > 0) {
        const double scan = vox / double(std::max(1, opt.block_mean));
        SplashMaskReport sr;
        res.splash_mask =
            splash_mask(gray, splash_in.empty() ? in : &splash_in, rep.threshold_per_slice,
                        residual_noise(DenoiseMethod::Gaussian, 1.5 * scan, rep.noise_sigma, s), sr, scan);
        rep.splash_mask_level = sr.level;
        rep.splashes_masked = sr.splashes;
        rep.splash_mask_voxels = sr.voxels;
        res.splash_blobs = std::move(sr.blobs);
        if (!sr.voxels) res.splash_mask = Volume<uint8_t>();
    }
    progress.report(1.0);
    return res;
}

}  // namespace tomodem
