// Exact Euclidean distance transform (Felzenszwalb-Huttenlocher lower envelope),
// separable over x, y, z with per-axis spacing. See tomodem/distance.hpp.
#include <algorithm>
#include <cmath>
#include <limits>

#include "tomodem/distance.hpp"

namespace tomodem {

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

// Lines along y or z are strided; gathering a bundle of adjacent x positions
// at once reads whole cache lines.
constexpr std::size_t kBundle = 16;

}  // namespace

void squared_distance_1d(std::span<const float> f, std::span<float> out, double step,
                         std::vector<int>& v, std::vector<double>& z) {
    const int n = static_cast<int>(f.size());
    v.resize(f.size());
    z.resize(f.size() + 1);
    const double s2 = step * step;
    int k = -1;
    for (int q = 0; q < n; ++q) {
        if (!std::isfinite(f[q])) continue;
        const double fq = f[q] + s2 * double(q) * double(q);
        while (k >= 0) {
            const int p = v[k];
            const double fp = f[p] + s2 * double(p) * double(p);
            // Abscissa where the parabolas rooted at p and q intersect.
            const double s = (fq - fp) / (2.0 * s2 * double(q - p));
            if (s <= z[k]) {
                --k;
            } else {
                ++k;
                v[k] = q;
                z[k] = s;
                z[k + 1] = std::numeric_limits<double>::infinity();
                break;
            }
        }
        if (k < 0) {
            k = 0;
            v[0] = q;
            z[0] = -std::numeric_limits<double>::infinity();
            z[1] = std::numeric_limits<double>::infinity();
        }
    }
    if (k < 0) {
        std::fill(out.begin(), out.end(), kInf);
        return;
    }
    int j = 0;
    for (int p = 0; p < n; ++p) {
        while (z[j + 1] < double(p)) ++j;
        const double d = step * double(p - v[j]);
        out[p] = static_cast<float>(d * d + f[v[j]]);
    }
}

bool has_background(const Volume<uint8_t>& binary) {
    return std::find(binary.values().begin(), binary.values().end(), uint8_t{0}) != binary.values().end();
}

Volume<float> squared_distance_map(const Volume<uint8_t>& binary, const Progress& progress) {
    const Dims d = binary.dims();
    const Spacing sp = binary.spacing();
    if (!(sp.x > 0 && sp.y > 0 && sp.z > 0) || !std::isfinite(sp.x) || !std::isfinite(sp.y) ||
        !std::isfinite(sp.z)) {
        throw InvalidInput("distance map: voxel size must be positive and finite");
    }
    Volume<float> out(d, sp, 0.0f);
    if (d.count() == 0) return out;
    const auto nx = static_cast<std::ptrdiff_t>(d.nx), ny = static_cast<std::ptrdiff_t>(d.ny),
               nz = static_cast<std::ptrdiff_t>(d.nz);

    // Pass 1, along x: f = 0 on background, +inf on foreground.
    progress.report(0.0);
#pragma omp parallel
    {
        std::vector<std::ptrdiff_t> nearest(d.nx);
#pragma omp for schedule(static)
        for (std::ptrdiff_t row = 0; row < ny * nz; ++row) {
            const uint8_t* in = binary.data() + row * nx;
            float* o = out.data() + row * nx;
            // On a binary line the lower envelope is the parabola of the
            // nearest background voxel: two scans find it, and the value is
            // formed as the envelope forms it, (step (p - v))^2 + 0.
            std::ptrdiff_t last = -1;
            for (std::ptrdiff_t i = 0; i < nx; ++i) {
                if (!in[i]) last = i;
                nearest[i] = last;
            }
            last = -1;
            for (std::ptrdiff_t i = nx - 1; i >= 0; --i) {
                if (!in[i]) last = i;
                if (last >= 0 && (nearest[i] < 0 || last - i < i - nearest[i])) nearest[i] = last;
            }
            for (std::ptrdiff_t i = 0; i < nx; ++i) {
                if (nearest[i] < 0) {
                    o[i] = kInf;
                    continue;
                }
                const double dd = sp.x * double(i - nearest[i]);
                o[i] = static_cast<float>(dd * dd + 0.0f);
            }
        }
    }
    progress.report(1.0 / 3.0);

    // Passes 2 and 3, along y and z, on bundles of adjacent x.
    auto strided_pass = [&](std::size_t n, std::size_t stride, double step, std::ptrdiff_t outer,
                            auto base_of) {
#pragma omp parallel
        {
            std::vector<int> v;
            std::vector<double> z;
            std::vector<float> f(n * kBundle), g(n);
#pragma omp for schedule(static)
            for (std::ptrdiff_t task = 0; task < outer; ++task) {
                const std::size_t o0 = base_of(task);  // index of the first element of the bundle
                const std::size_t i0 = o0 % d.nx;
                const std::size_t nb = std::min(kBundle, d.nx - i0);
                for (std::size_t p = 0; p < n; ++p) {
                    const float* src = out.data() + o0 + p * stride;
                    for (std::size_t b = 0; b < nb; ++b) f[b * n + p] = src[b];
                }
                for (std::size_t b = 0; b < nb; ++b) {
                    const float* line = f.data() + b * n;
                    // A line of background only (outside the container) stays 0.
                    if (std::all_of(line, line + n, [](float x) { return x == 0.0f; })) continue;
                    squared_distance_1d(std::span<const float>(line, n), g, step, v, z);
                    float* dst = out.data() + o0 + b;
                    for (std::size_t p = 0; p < n; ++p) dst[p * stride] = g[p];
                }
            }
        }
    };
    const std::size_t bundles_per_row = (d.nx + kBundle - 1) / kBundle;
    if (d.ny > 1) {
        strided_pass(d.ny, d.nx, sp.y, static_cast<std::ptrdiff_t>(bundles_per_row * d.nz),
                     [&](std::ptrdiff_t t) {
                         const std::size_t k = std::size_t(t) / bundles_per_row;
                         const std::size_t b = std::size_t(t) % bundles_per_row;
                         return k * d.slice() + b * kBundle;
                     });
    }
    progress.report(2.0 / 3.0);
    if (d.nz > 1) {
        strided_pass(d.nz, d.slice(), sp.z, static_cast<std::ptrdiff_t>(bundles_per_row * d.ny),
                     [&](std::ptrdiff_t t) {
                         const std::size_t j = std::size_t(t) / bundles_per_row;
                         const std::size_t b = std::size_t(t) % bundles_per_row;
                         return j * d.nx + b * kBundle;
                     });
    }
    progress.report(1.0);
    return out;
}

Volume<float> distance_map(const Volume<uint8_t>& binary, const Progress& progress) {
    Volume<float> out = squared_distance_map(binary, progress);
    float* p = out.data();
    const auto n = static_cast<std::ptrdiff_t>(out.size());
#pragma omp parallel for schedule(static)
    for (std::ptrdiff_t i = 0; i < n; ++i) p[i] = std::sqrt(p[i]);
    return out;
}

}  // namespace tomodem
