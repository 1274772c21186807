// Denoising filters and block downsampling; see tomodem/preprocess.hpp.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "core/rank_value.hpp"
#include "tomodem/preprocess.hpp"

namespace tomodem {

std::string to_string(DenoiseMethod m) {
    switch (m) {
        case DenoiseMethod::Gaussian: return "gaussian";
        case DenoiseMethod::Median: return "median";
        case DenoiseMethod::Bilateral: return "bilateral";
        case DenoiseMethod::None: return "none";
    }
    return "none";
}

DenoiseMethod parse_denoise_method(const std::string& s) {
    if (s == "gaussian") return DenoiseMethod::Gaussian;
    if (s == "median") return DenoiseMethod::Median;
    if (s == "bilateral") return DenoiseMethod::Bilateral;
    if (s == "none") return DenoiseMethod::None;
    throw InvalidInput("denoise method '" + s + "' is not one of gaussian, median, bilateral, none");
}

namespace {

std::vector<float> gaussian_kernel(double sigma_vox) {
    const int r = std::max(1, static_cast<int>(std::ceil(3.0 * sigma_vox)));
    std::vector<float> k(2 * r + 1);
    double sum = 0;
    for (int i = -r; i <= r; ++i) sum += (k[i + r] = static_cast<float>(std::exp(-0.5 * i * i / (sigma_vox * sigma_vox))));
    for (auto& w : k) w = static_cast<float>(w / sum);
    return k;
}

// The edge-replicated line is convolved tap by tap, so the inner loop runs
// over the line and vectorises; each output still sums its taps in order
// from -r to r (float products, double sums), as a per-output loop would.
__attribute__((target_clones("arch=x86-64-v3", "default")))
void convolve_line(const float* in, float* out, std::size_t n, const std::vector<float>& k) {
    const int r = static_cast<int>(k.size() / 2);
    const auto last = static_cast<std::ptrdiff_t>(n) - 1;
    thread_local std::vector<float> pad;
    thread_local std::vector<double> acc;
    pad.resize(n + 2 * r), acc.assign(n, 0.0);
    for (std::ptrdiff_t i = 0; i < static_cast<std::ptrdiff_t>(pad.size()); ++i)
        pad[i] = in[std::clamp<std::ptrdiff_t>(i - r, 0, last)];
    for (int t = 0; t <= 2 * r; ++t) {
        const float kt = k[t];
        const float* src = pad.data() + t;
        double* a = acc.data();
        for (std::size_t p = 0; p < n; ++p) a[p] += kt * src[p];
    }
    for (std::size_t p = 0; p < n; ++p) out[p] = static_cast<float>(acc[p]);
}

// Convolves v in place along one axis (0 x, 1 y, 2 z).
__attribute__((target_clones("arch=x86-64-v3", "default")))
void convolve_axis(Volume<float>& v, int axis, const std::vector<float>& k) {
    const Dims d = v.dims();
    if (axis == 0) {
#pragma omp parallel
        {
            std::vector<float> buf(d.nx);
#pragma omp for schedule(static)
            for (std::ptrdiff_t row = 0; row < static_cast<std::ptrdiff_t>(d.ny * d.nz); ++row) {
                float* line = v.data() + row * d.nx;
                std::copy(line, line + d.nx, buf.begin());
                convolve_line(buf.data(), line, d.nx, k);
            }
        }
        return;
    }
    // Along y or z, whole rows at a time (the loops run along x and
    // vectorise): output row (j, k) sums, tap by tap in the same order and
    // with the same float products and double sums as convolve_line, the
    // input rows at the tap's offset, edge-replicated. Each thread copies the
    // plane it convolves (a slice for y, the rows of one j for z), so the
    // volume is convolved in place.
    const std::size_t nx = d.nx, n = axis == 1 ? d.ny : d.nz, planes = axis == 1 ? d.nz : d.ny;
    const int r = static_cast<int>(k.size() / 2);
    auto row_of = [&](std::size_t plane, std::size_t q) {  // row q of the line direction in the plane
        return axis == 1 ? v.data() + plane * d.slice() + q * nx : v.data() + q * d.slice() + plane * nx;
    };
#pragma omp parallel
    {
        std::vector<float> P(n * nx);
        std::vector<double> acc(nx);
#pragma omp for schedule(static)
        for (std::ptrdiff_t pl = 0; pl < static_cast<std::ptrdiff_t>(planes); ++pl) {
            const auto plane = static_cast<std::size_t>(pl);
            for (std::size_t q = 0; q < n; ++q) std::copy(row_of(plane, q), row_of(plane, q) + nx, P.data() + q * nx);
            for (std::size_t q = 0; q < n; ++q) {
                std::fill(acc.begin(), acc.end(), 0.0);
                double* a = acc.data();
                for (int t = 0; t <= 2 * r; ++t) {
                    const float kt = k[t];
                    const auto qq = std::clamp<std::ptrdiff_t>(static_cast<std::ptrdiff_t>(q) + t - r, 0,
                                                               static_cast<std::ptrdiff_t>(n) - 1);
                    const float* src = P.data() + static_cast<std::size_t>(qq) * nx;
                    for (std::size_t x = 0; x < nx; ++x) a[x] += kt * src[x];
                }
                float* out = row_of(plane, q);
                for (std::size_t x = 0; x < nx; ++x) out[x] = static_cast<float>(a[x]);
            }
        }
    }
}

}  // namespace

Volume<float> gaussian_filter(const Volume<float>& v, double sigma_um) {
    if (!(sigma_um >= 0) || !std::isfinite(sigma_um)) {
        throw InvalidInput("gaussian filter: sigma must be a finite non-negative number of micrometres");
    }
    Volume<float> out = v;
    if (sigma_um == 0 || v.size() == 0) return out;
    const Spacing s = v.spacing();
    const double sig[3] = {sigma_um / s.x, sigma_um / s.y, sigma_um / s.z};
    const std::size_t n[3] = {v.nx(), v.ny(), v.nz()};
    for (int a = 0; a < 3; ++a) {
        if (n[a] > 1 && sig[a] > 0.05) convolve_axis(out, a, gaussian_kernel(sig[a]));
    }
    return out;
}

Volume<float> median_filter(const Volume<float>& v, int r) {
    if (r < 0 || r > 3) throw InvalidInput("median filter: radius must be 0..3 voxels, got " + std::to_string(r));
    Volume<float> out(v.dims(), v.spacing());
    const auto nx = static_cast<std::ptrdiff_t>(v.nx()), ny = static_cast<std::ptrdiff_t>(v.ny()),
               nz = static_cast<std::ptrdiff_t>(v.nz());
#pragma omp parallel
    {
        std::vector<float> w;
#pragma omp for schedule(static)
        for (std::ptrdiff_t k = 0; k < nz; ++k)
            for (std::ptrdiff_t j = 0; j < ny; ++j)
                for (std::ptrdiff_t i = 0; i < nx; ++i) {
                    w.clear();
                    for (int dz = -r; dz <= r; ++dz)
                        for (int dy = -r; dy <= r; ++dy)
                            for (int dx = -r; dx <= r; ++dx)
                                w.push_back(v(std::clamp<std::ptrdiff_t>(i + dx, 0, nx - 1),
                                              std::clamp<std::ptrdiff_t>(j + dy, 0, ny - 1),
                                              std::clamp<std::ptrdiff_t>(k + dz, 0, nz - 1)));
                    std::nth_element(w.begin(), w.begin() + w.size() / 2, w.end());
                    out(i, j, k) = w[w.size() / 2];
                }
    }
    return out;
}

Volume<float> bilateral_filter(const Volume<float>& v, double sigma_um, double sigma_range) {
    if (!(sigma_um > 0) || !(sigma_range > 0)) throw InvalidInput("bilateral filter: both sigmas must be positive");
    const Spacing s = v.spacing();
    const int rx = static_cast<int>(std::ceil(2 * sigma_um / s.x)), ry = static_cast<int>(std::ceil(2 * sigma_um / s.y)),
              rz = static_cast<int>(std::ceil(2 * sigma_um / s.z));
    struct Tap { int dx, dy, dz; float w; };
    std::vector<Tap> taps;
    for (int dz = -rz; dz <= rz; ++dz)
        for (int dy = -ry; dy <= ry; ++dy)
            for (int dx = -rx; dx <= rx; ++dx) {
                const double d2 = (dx * s.x) * (dx * s.x) + (dy * s.y) * (dy * s.y) + (dz * s.z) * (dz * s.z);
                if (d2 > 4.0 * sigma_um * sigma_um) continue;
                taps.push_back({dx, dy, dz, static_cast<float>(std::exp(-0.5 * d2 / (sigma_um * sigma_um)))});
            }
    const float inv2r = static_cast<float>(0.5 / (sigma_range * sigma_range));
    Volume<float> out(v.dims(), v.spacing());
    const auto nx = static_cast<std::ptrdiff_t>(v.nx()), ny = static_cast<std::ptrdiff_t>(v.ny()),
               nz = static_cast<std::ptrdiff_t>(v.nz());
#pragma omp parallel for schedule(static)
    for (std::ptrdiff_t k = 0; k < nz; ++k)
        for (std::ptrdiff_t j = 0; j < ny; ++j)
            for (std::ptrdiff_t i = 0; i < nx; ++i) {
                const float c = v(i, j, k);
                double acc = 0, wsum = 0;
                for (const Tap& t : taps) {
                    const float q = v(std::clamp<std::ptrdiff_t>(i + t.dx, 0, nx - 1),
                                      std::clamp<std::ptrdiff_t>(j + t.dy, 0, ny - 1),
                                      std::clamp<std::ptrdiff_t>(k + t.dz, 0, nz - 1));
                    const float w = t.w * std::exp(-(q - c) * (q - c) * inv2r);
                    acc += w * q;
                    wsum += w;
                }
                out(i, j, k) = static_cast<float>(acc / wsum);
            }
    return out;
}

Volume<float> denoise(const Volume<float>& v, DenoiseMethod m, double sigma_um, double noise_sigma) {
    switch (m) {
        case DenoiseMethod::Gaussian: return gaussian_filter(v, sigma_um);
        case DenoiseMethod::Median: {
            const double vox = std::min({v.spacing().x, v.spacing().y, v.spacing().z});
            return median_filter(v, std::clamp(static_cast<int>(std::lround(sigma_um / vox)), 1, 3));
        }
        case DenoiseMethod::Bilateral: return bilateral_filter(v, sigma_um, std::max(1e-6, 2.0 * noise_sigma));
        case DenoiseMethod::None: return v;
    }
    return v;
}

template <class T>
Volume<float> downsample_mean(const Volume<T>& v, int k) {
    if (k < 1 || k > 64) throw InvalidInput("downsample: factor must be 1..64, got " + std::to_string(k));
    const Dims d = v.dims();
    const Spacing s = v.spacing();
    const Dims o{(d.nx + k - 1) / k, (d.ny + k - 1) / k, (d.nz + k - 1) / k};
    Volume<float> out(o, Spacing{s.x * k, s.y * k, s.z * k});
#pragma omp parallel for schedule(static)
    for (std::ptrdiff_t kk = 0; kk < static_cast<std::ptrdiff_t>(o.nz); ++kk)
        for (std::size_t jj = 0; jj < o.ny; ++jj)
            for (std::size_t ii = 0; ii < o.nx; ++ii) {
                double acc = 0;
                std::size_t n = 0;
                for (std::size_t z = kk * k; z < std::min(d.nz, std::size_t(kk + 1) * k); ++z)
                    for (std::size_t y = jj * k; y < std::min(d.ny, (jj + 1) * k); ++y)
                        for (std::size_t x = ii * k; x < std::min(d.nx, (ii + 1) * k); ++x, ++n) acc += v(x, y, z);
                out(ii, jj, kk) = static_cast<float>(acc / double(n));
            }
    return out;
}

template Volume<float> downsample_mean(const Volume<uint8_t>&, int);
template Volume<float> downsample_mean(const Volume<uint16_t>&, int);
template Volume<float> downsample_mean(const Volume<float>&, int);

double estimate_noise_sigma(const Volume<float>& v) {
    const std::size_t rows = v.ny() * v.nz();
    if (v.nx() < 2 || rows == 0) return 0.0;
    const std::size_t step = std::max<std::size_t>(1, rows * v.nx() / 2000000);
    const std::size_t m = (rows + step - 1) / step * (v.nx() - 1);
    // The absolute differences of x-neighbours on every step-th row, in the
    // same order on both passes of the selection.
    auto each = [&](auto&& f) {
        for (std::size_t row = 0; row < rows; row += step) {
            const float* p = v.data() + row * v.nx();
            for (std::size_t i = 0; i + 1 < v.nx(); ++i) f(std::abs(p[i + 1] - p[i]));
        }
    };
    return 1.4826 * rank_value_streamed(m / 2, each) / std::sqrt(2.0);
}

TwoPhaseLevels isodata_levels(std::span<const float> values) {
    TwoPhaseLevels L;
    if (values.empty()) return L;
    float lo = values[0], hi = values[0];
    for (float x : values) {
        lo = std::min(lo, x);
        hi = std::max(hi, x);
    }
    if (!(hi > lo)) {
        L.void_level = L.glass_level = L.threshold = lo;
        return L;
    }
    constexpr int nb = 2048;
    std::vector<double> h(nb, 0.0);
    const double w = (double(hi) - lo) / nb;
    for (float x : values) h[std::min(nb - 1, static_cast<int>((x - lo) / w))] += 1;
    auto centre = [&](int b) { return lo + (b + 0.5) * w; };
    double mean = 0, tot = 0;
    for (int b = 0; b < nb; ++b) mean += h[b] * centre(b), tot += h[b];
    double t = mean / tot;
    double m0 = t, m1 = t, n0 = 0, n1 = 0;
    for (int it = 0; it < 200; ++it) {
        double s0 = 0, s1 = 0;
        n0 = n1 = 0;
        for (int b = 0; b < nb; ++b) {
            if (centre(b) <= t) s0 += h[b] * centre(b), n0 += h[b];
            else s1 += h[b] * centre(b), n1 += h[b];
        }
        if (n0 == 0 || n1 == 0) break;
        m0 = s0 / n0;
        m1 = s1 / n1;
        const double tn = 0.5 * (m0 + m1);
        if (std::abs(tn - t) < 0.25 * w) {
            t = tn;
            break;
        }
        t = tn;
    }
    double v0 = 0, v1 = 0;
    for (int b = 0; b < nb; ++b) {
        const double c = centre(b);
        if (c <= t) v0 += h[b] * (c - m0) * (c - m0);
        else v1 += h[b] * (c - m1) * (c - m1);
    }
    L.void_level = m0;
    L.glass_level = m1;
    L.threshold = t;
    L.void_sd = n0 > 0 ? std::sqrt(v0 / n0) : 0;
    L.glass_sd = n1 > 0 ? std::sqrt(v1 / n1) : 0;
    L.glass_fraction = n1 / tot;
    const double pooled = std::sqrt(0.5 * (L.void_sd * L.void_sd + L.glass_sd * L.glass_sd));
    L.separation = pooled > 0 ? (m1 - m0) / pooled : 0;
    L.bimodal = L.separation > 4.0 && L.glass_fraction > 0.002 && L.glass_fraction < 0.998;  // refined by preprocess
    return L;
}

}  // namespace tomodem
