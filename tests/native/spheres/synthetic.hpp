// Small synthetic tomographs for the detection tests: spheres (or ellipsoids)
// with exact partial-volume edges, optional air bubbles, a Gaussian PSF, a
// bright/dark phase-contrast fringe, an optional container wall and Gaussian
// noise with a fixed seed. Gray levels as in the paper: void 145, glass 160.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <vector>

#include "tomodem/beads.hpp"
#include "tomodem/distance.hpp"
#include "tomodem/preprocess.hpp"
#include "tomodem/volume.hpp"
#include "tomodem/watershed.hpp"

namespace tomodem::testing {

struct SynthBead {
    double x, y, z, r;                 // voxel units (pixel edges on integers)
    double ax = 1, ay = 1, az = 1;     // ellipsoid semi-axes factors (1: sphere)
    double bubble_r = 0;               // air bubble radius at the centre (+ offset)
    std::array<double, 3> bubble_off{0, 0, 0};
};

struct SynthOptions {
    std::size_t nx = 48, ny = 48, nz = 48;
    double void_level = 145, glass_level = 160;
    double noise = 14;
    double psf_sigma = 0.7;            // voxels
    double fringe = 0;                 // amplitude (gray) of the fringe
    double z_drift = 0;                // gray per slice added to everything
    double wall_r = 0, wall_thickness = 4, wall_level = 200;  // 0: no wall; centred in x, y
    double outside_level = 145;
    double plate_z = 0, plate_level = 190;  // a bright bottom plate below z = plate_z (voxels; 0: none)
    unsigned seed = 7;
    int supersample = 4;
};

// Fraction of voxel (i,j,k) inside the body (box partial volume, supersampled near the edge).
inline double inside_fraction(const SynthBead& b, double i, double j, double k, int ss) {
    auto f = [&](double x, double y, double z) {
        const double dx = (x - b.x) / b.ax, dy = (y - b.y) / b.ay, dz = (z - b.z) / b.az;
        double in = (dx * dx + dy * dy + dz * dz <= b.r * b.r) ? 1.0 : 0.0;
        if (in && b.bubble_r > 0) {
            const double ex = x - b.x - b.bubble_off[0], ey = y - b.y - b.bubble_off[1], ez = z - b.z - b.bubble_off[2];
            if (ex * ex + ey * ey + ez * ez <= b.bubble_r * b.bubble_r) in = 0.0;
        }
        return in;
    };
    const double cx = i + 0.5, cy = j + 0.5, cz = k + 0.5;
    const double dx = (cx - b.x) / b.ax, dy = (cy - b.y) / b.ay, dz = (cz - b.z) / b.az;
    const double rho = std::sqrt(dx * dx + dy * dy + dz * dz);
    const double amax = std::max({b.ax, b.ay, b.az});
    bool near_bubble = false;
    if (b.bubble_r > 0) {
        const double ex = cx - b.x - b.bubble_off[0], ey = cy - b.y - b.bubble_off[1], ez = cz - b.z - b.bubble_off[2];
        near_bubble = std::abs(std::sqrt(ex * ex + ey * ey + ez * ez) - b.bubble_r) < 1.0;
    }
    if (std::abs(rho - b.r) > 1.0 * amax && !near_bubble) return f(cx, cy, cz);
    double acc = 0;
    for (int a = 0; a < ss; ++a)
        for (int c = 0; c < ss; ++c)
            for (int e = 0; e < ss; ++e) acc += f(i + (a + 0.5) / ss, j + (c + 0.5) / ss, k + (e + 0.5) / ss);
    return acc / (ss * ss * ss);
}

// Gray volume (float) of the beads; spacing in um per voxel.
inline Volume<float> render(const std::vector<SynthBead>& beads, const SynthOptions& o, double spacing_um = 1.0) {
    Volume<float> glass(Dims{o.nx, o.ny, o.nz}, Spacing{1, 1, 1}, 0.0f);
    for (const SynthBead& b : beads) {
        const double ext = b.r * std::max({b.ax, b.ay, b.az}) + 4;
        for (std::ptrdiff_t k = std::max<std::ptrdiff_t>(0, std::floor(b.z - ext)); k < std::min<std::ptrdiff_t>(o.nz, std::ceil(b.z + ext)); ++k)
            for (std::ptrdiff_t j = std::max<std::ptrdiff_t>(0, std::floor(b.y - ext)); j < std::min<std::ptrdiff_t>(o.ny, std::ceil(b.y + ext)); ++j)
                for (std::ptrdiff_t i = std::max<std::ptrdiff_t>(0, std::floor(b.x - ext)); i < std::min<std::ptrdiff_t>(o.nx, std::ceil(b.x + ext)); ++i)
                    glass(i, j, k) = static_cast<float>(std::min(1.0, glass(i, j, k) + inside_fraction(b, i, j, k, o.supersample)));
    }
    // Wall: a bright cylinder shell about the image centre (x, y).
    Volume<float> extra(glass.dims(), glass.spacing(), 0.0f);
    if (o.wall_r > 0) {
        const double cx = o.nx / 2.0, cy = o.ny / 2.0;
        for (std::size_t k = 0; k < o.nz; ++k)
            for (std::size_t j = 0; j < o.ny; ++j)
                for (std::size_t i = 0; i < o.nx; ++i) {
                    const double r = std::hypot(i + 0.5 - cx, j + 0.5 - cy);
                    if (r >= o.wall_r && r < o.wall_r + o.wall_thickness) extra(i, j, k) = static_cast<float>(o.wall_level - o.void_level);
                    else if (r >= o.wall_r + o.wall_thickness) extra(i, j, k) = static_cast<float>(o.outside_level - o.void_level);
                }
    }
    if (o.plate_z > 0) {
        for (std::size_t k = 0; k < o.nz; ++k) {
            // the slice's share of the plate (partial volume)
            const double f = std::clamp(o.plate_z - double(k), 0.0, 1.0);
            if (f <= 0) continue;
            for (std::size_t j = 0; j < o.ny; ++j)
                for (std::size_t i = 0; i < o.nx; ++i) extra(i, j, k) += static_cast<float>(f * (o.plate_level - o.void_level));
        }
    }
    Volume<float> gb = glass, eb = extra;
    if (o.psf_sigma > 0) {
        gb = gaussian_filter(glass, o.psf_sigma);
        if (o.wall_r > 0 || o.plate_z > 0) eb = gaussian_filter(extra, o.psf_sigma);
    }
    // Phase contrast: -kappa * (discrete) Laplacian of the blurred glass
    // fraction, kappa scaled so that a flat edge peaks at `fringe` gray.
    const double s = std::max(0.3, o.psf_sigma);
    const double kappa = o.fringe * s * s * std::sqrt(2.0 * 3.141592653589793) * std::exp(0.5);
    Volume<float> g(glass.dims(), Spacing{spacing_um, spacing_um, spacing_um});
    std::mt19937 rng(o.seed);
    std::normal_distribution<double> N(0.0, 1.0);
    auto at = [&](std::ptrdiff_t i, std::ptrdiff_t j, std::ptrdiff_t k) {
        i = std::clamp<std::ptrdiff_t>(i, 0, o.nx - 1), j = std::clamp<std::ptrdiff_t>(j, 0, o.ny - 1),
        k = std::clamp<std::ptrdiff_t>(k, 0, o.nz - 1);
        return double(gb(i, j, k));
    };
    for (std::size_t k = 0; k < o.nz; ++k)
        for (std::size_t j = 0; j < o.ny; ++j)
            for (std::size_t i = 0; i < o.nx; ++i) {
                const std::ptrdiff_t I = i, J = j, K = k;
                const double lap = at(I + 1, J, K) + at(I - 1, J, K) + at(I, J + 1, K) + at(I, J - 1, K) + at(I, J, K + 1) +
                                   at(I, J, K - 1) - 6 * at(I, J, K);
                const double v = o.void_level + (o.glass_level - o.void_level) * gb(i, j, k) + eb(i, j, k) -
                                 kappa * lap + o.z_drift * double(k) + o.noise * N(rng);
                g(i, j, k) = static_cast<float>(v);
            }
    return g;
}

inline Volume<uint8_t> to_u8(const Volume<float>& v) {
    Volume<uint8_t> o(v.dims(), v.spacing());
    for (std::size_t p = 0; p < v.size(); ++p)
        o.data()[p] = static_cast<uint8_t>(std::clamp(std::lround(v.data()[p]), 0L, 255L));
    return o;
}

// Binary ground truth (centre of voxel inside a bead).
inline Volume<uint8_t> truth_binary(const std::vector<SynthBead>& beads, std::size_t nx, std::size_t ny, std::size_t nz,
                                    double spacing_um = 1.0) {
    Volume<uint8_t> b(Dims{nx, ny, nz}, Spacing{spacing_um, spacing_um, spacing_um}, 0);
    for (const SynthBead& s : beads)
        for (std::size_t k = 0; k < nz; ++k)
            for (std::size_t j = 0; j < ny; ++j)
                for (std::size_t i = 0; i < nx; ++i)
                    if (inside_fraction(s, i, j, k, 1) > 0.5) b(i, j, k) = 255;
    return b;
}

// Label images for the fit/merge/split tests: voxels whose centre lies within
// r of (cx, cy, cz) (voxel units) get `label`.
inline void paint_ball(LabelVolume& L, double cx, double cy, double cz, double r, std::uint32_t label) {
    for (std::size_t k = 0; k < L.nz(); ++k)
        for (std::size_t j = 0; j < L.ny(); ++j)
            for (std::size_t i = 0; i < L.nx(); ++i)
                if (std::hypot(i + 0.5 - cx, j + 0.5 - cy, k + 0.5 - cz) <= r) L(i, j, k) = label;
}

inline LabelVolume ball_labels(Dims d, double cx, double cy, double cz, double r, std::uint32_t label, Spacing s = {}) {
    LabelVolume L(d, s, 0u);
    paint_ball(L, cx, cy, cz, r, label);
    return L;
}

// The exact distance map of a label image's foreground.
inline Volume<float> distance_of(const LabelVolume& L) {
    Volume<uint8_t> b(L.dims(), L.spacing());
    for (std::size_t p = 0; p < L.size(); ++p) b.data()[p] = L.data()[p] ? 255 : 0;
    return distance_map(b);
}

// A small packing: a side^3 lattice (2 x 2 x 2 by default) of touching beads
// of radius about r (voxels) with gap between them, centred in a cube of
// side n, jittered by seed.
inline std::vector<SynthBead> touching_lattice(double r, double gap, std::size_t n, unsigned seed = 1, int side = 2) {
    std::vector<SynthBead> b;
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> U(-0.5, 0.5);
    const double step = 2 * r + gap, mid = 0.5 * (side - 1);
    for (int k = 0; k < side; ++k)
        for (int j = 0; j < side; ++j)
            for (int i = 0; i < side; ++i)
                b.push_back({n / 2.0 + (i - mid) * step + U(rng), n / 2.0 + (j - mid) * step + U(rng),
                             n / 2.0 + (k - mid) * step + U(rng), r + 0.6 * U(rng)});
    return b;
}

// The truth as a bead list (ids from 1), each centre moved by shift and each
// radius by dr: a refinement's start.
inline BeadList bead_list(const std::vector<SynthBead>& truth, std::array<double, 3> shift = {0, 0, 0}, double dr = 0) {
    BeadList beads(truth.size());
    for (std::size_t i = 0; i < truth.size(); ++i) {
        beads[i].id = static_cast<std::int64_t>(i + 1);
        beads[i].centre_um = {truth[i].x + shift[0], truth[i].y + shift[1], truth[i].z + shift[2]};
        beads[i].radius_um = truth[i].r + dr;
    }
    return beads;
}

// Distance (voxels) from a fitted bead's centre to the truth's.
inline double centre_error(const Bead& got, const SynthBead& truth) {
    return std::hypot(got.centre_um[0] - truth.x, got.centre_um[1] - truth.y, got.centre_um[2] - truth.z);
}

// Errors (voxels) of the detected beads against the truth: for each truth
// bead the nearest detected centre, counted when within half its radius.
struct MatchErrors {
    int found = 0, missed = 0;
    double sc = 0, sr = 0, br = 0;  // sums of squared centre / radius errors, of radius errors
};
inline void add_match_errors(const std::vector<SynthBead>& truth, const BeadList& got, MatchErrors& s) {
    for (const auto& t : truth) {
        double bd = 1e30;
        const Bead* best = nullptr;
        for (const Bead& g : got) {
            const double d = std::hypot(g.centre_um[0] - t.x, g.centre_um[1] - t.y, g.centre_um[2] - t.z);
            if (d < bd) bd = d, best = &g;
        }
        if (!best || bd > 0.5 * t.r) {
            ++s.missed;
            continue;
        }
        ++s.found;
        const double dr = best->radius_um - t.r;
        s.sc += bd * bd, s.sr += dr * dr, s.br += dr;
    }
}

}  // namespace tomodem::testing
