// Ring artifacts: concentric gray offsets about the rotation axis, measured
// against the binary image and subtracted before the sub-voxel refinement
// (tomodem/preprocess.hpp).
//
// A ring of a detector pixel adds a few gray to a thin cylinder about the
// reconstruction's centre, over a range of slices. On an edge it shifts the
// fitted surface: on the medium phantom (40 rings of 3-10 gray, 0.5-2
// voxels wide) rings alone took the refined centre RMS from 1.15 to 1.31 um.
// The radial mean of the image itself mixes the rings with the packing's
// own radial structure (wall layering, a bead's edge along an annulus), and
// a high-pass fine enough to keep the rings keeps much of that too. Against
// the binary image (void + contrast x the blurred binary, levels following
// the per-slice threshold) the residual's radial mean is the rings and the
// noise; a wide radial trend (8 voxels) left by the model's misfit is taken
// out, and an estimate within two standard errors of zero is shrunk to it.
// With rings, splashes and everything else of the phantom on, the refined
// centre RMS of `medium` went from 1.61 to 1.48 um (seed 1) and from 1.74 to
// 1.46 um (seed 2); without splashes from 1.31 to 1.16 um, the ring-free
// figure. Concentric structure the binary lacks is measured as rings too:
// the wall's blur inside the container margin (up to 14 gray, which the fit
// of a bead at the wall is better without) and the plate and hole tube
// below the bottom (kept to the contrast).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "tomodem/preprocess.hpp"

namespace tomodem {

namespace {

// Gaussian smoothing of a profile (bins), borders replicated.
std::vector<double> smooth(const std::vector<double>& v, double sigma_bins) {
    const int h = std::max(1, static_cast<int>(std::ceil(3 * sigma_bins)));
    std::vector<double> w(2 * h + 1);
    double ws = 0;
    for (int t = -h; t <= h; ++t) ws += w[t + h] = std::exp(-0.5 * t * t / (sigma_bins * sigma_bins));
    std::vector<double> out(v.size(), 0.0);
    const auto n = static_cast<std::ptrdiff_t>(v.size());
    for (std::ptrdiff_t b = 0; b < n; ++b) {
        double s = 0;
        for (int t = -h; t <= h; ++t) s += w[t + h] * v[std::clamp<std::ptrdiff_t>(b + t, 0, n - 1)];
        out[b] = s / ws;
    }
    return out;
}

}  // namespace

RingProfile estimate_rings(const Volume<float>& gray, const Volume<uint8_t>& binary, const std::vector<uint8_t>* inside,
                           const TwoPhaseLevels& levels, const std::vector<double>& threshold_per_slice) {
    RingProfile rp;
    const Dims d = gray.dims();
    const Spacing s = gray.spacing();
    if (d.count() == 0 || binary.dims().count() != d.count() || threshold_per_slice.size() != d.nz) return rp;
    rp.centre_x_um = 0.5 * double(d.nx) * s.x;
    rp.centre_y_um = 0.5 * double(d.ny) * s.y;
    rp.bin_um = 0.25 * std::min(s.x, s.y);
    rp.bins = static_cast<std::size_t>(std::hypot(rp.centre_x_um, rp.centre_y_um) / rp.bin_um) + 2;
    rp.nz = d.nz;
    rp.slice_um = s.z;
    // Model: void + contrast x the binary. Unblurred: the blur's misfit is
    // odd across an edge and cancels in an annulus mean (blurring it by a
    // voxel changed no figure on `medium` and cost a float copy of the volume).
    const double contrast = levels.glass_level - levels.void_level;
    // Per slice: sums of the residual and of its square, and counts, per radial bin.
    // Radial bin of each column (nearest bin centre), the same in every slice.
    std::vector<std::uint32_t> column_bin(d.slice());
    for (std::size_t j = 0; j < d.ny; ++j)
        for (std::size_t i = 0; i < d.nx; ++i)
            column_bin[j * d.nx + i] = static_cast<std::uint32_t>(
                std::hypot((double(i) + 0.5) * s.x - rp.centre_x_um, (double(j) + 0.5) * s.y - rp.centre_y_um) / rp.bin_um + 0.5);
    std::vector<double> sum(d.nz * rp.bins, 0.0), sum2(d.nz * rp.bins, 0.0), cnt(d.nz * rp.bins, 0.0);
    for (std::size_t k = 0; k < d.nz; ++k) {
        const double shift = std::isfinite(threshold_per_slice[k]) ? threshold_per_slice[k] - levels.threshold : 0.0;
        const double void_k = levels.void_level + shift;
        for (std::size_t c = 0; c < d.slice(); ++c) {
            const std::size_t p = k * d.slice() + c;
            if (inside && !(*inside)[p]) continue;
            const double r = gray.data()[p] - (void_k + (binary.data()[p] ? contrast : 0.0));
            const std::size_t b = k * rp.bins + column_bin[c];
            sum[b] += r, sum2[b] += r * r, cnt[b] += 1;
        }
    }
    // Windows of 13 slices (rings change slowly along z), then the radial trend out.
    const std::size_t half = 6;
    rp.offset.assign(d.nz * rp.bins, 0.0f);
    std::vector<double> m(rp.bins), se(rp.bins);
    for (std::size_t k = 0; k < d.nz; ++k) {
        const std::size_t k0 = k >= half ? k - half : 0, k1 = std::min(d.nz - 1, k + half);
        for (std::size_t b = 0; b < rp.bins; ++b) {
            double S = 0, S2 = 0, N = 0;
            for (std::size_t q = k0; q <= k1; ++q) S += sum[q * rp.bins + b], S2 += sum2[q * rp.bins + b], N += cnt[q * rp.bins + b];
            m[b] = N > 0 ? S / N : 0.0;
            se[b] = N > 1 ? std::sqrt(std::max(0.0, S2 / N - m[b] * m[b]) / N) : 1e30;
        }
        const std::vector<double> trend = smooth(m, 8.0 * std::min(s.x, s.y) / rp.bin_um);
        for (std::size_t b = 0; b < rp.bins; ++b) {
            const double e = m[b] - trend[b];
            const double keep = e * e > 0 ? std::max(0.0, 1.0 - 4.0 * se[b] * se[b] / (e * e)) : 0.0;
            // A ring stronger than the glass/air contrast would have broken
            // the threshold: a larger residual is structure the binary lacks
            // (the plate and the hole tube below it), kept to the contrast.
            const double ring = std::clamp(e * keep, -contrast, contrast);
            rp.offset[k * rp.bins + b] = static_cast<float>(se[b] < 1e29 ? ring : 0.0);
        }
    }
    return rp;
}

RingLookup::RingLookup(const RingProfile& rp, const Dims& dims, const Spacing& sp) {
    if (rp.offset.empty() || rp.bins < 2 || !(rp.slice_um > 0)) return;
    rings_ = &rp;
    nx_ = dims.nx;
    bin_.resize(dims.nx * dims.ny);
    frac_.resize(dims.nx * dims.ny);
    for (std::size_t j = 0; j < dims.ny; ++j)
        for (std::size_t i = 0; i < dims.nx; ++i) {
            const double t = std::hypot((double(i) + 0.5) * sp.x - rp.centre_x_um, (double(j) + 0.5) * sp.y - rp.centre_y_um) / rp.bin_um;
            const auto b = static_cast<std::size_t>(t);
            // Beyond the profile: bin bins - 2 at weight 1 would extrapolate; use the last bin pair's end, whose offset is 0.
            const bool inside = b + 1 < rp.bins;
            bin_[j * nx_ + i] = static_cast<std::uint32_t>(inside ? b : rp.bins - 2);
            frac_[j * nx_ + i] = inside ? static_cast<float>(t - double(b)) : 1.0f;
        }
    slice_row_.resize(dims.nz);
    for (std::size_t k = 0; k < dims.nz; ++k) {
        const auto kk = static_cast<std::size_t>((double(k) + 0.5) * sp.z / rp.slice_um);
        slice_row_[k] = kk < rp.nz ? static_cast<std::ptrdiff_t>(kk) : -1;
    }
}

void RingLookup::subtract(float* slice, std::size_t k) const {
    const float* off = row(k);
    if (!off) return;
    for (std::size_t c = 0; c < bin_.size(); ++c) slice[c] -= offset(off, c);
}

void subtract_rings(Volume<float>& gray, const RingProfile& rp) {
    const RingLookup lookup(rp, gray.dims(), gray.spacing());
    if (lookup.empty()) return;
    for (std::size_t k = 0; k < gray.nz(); ++k) lookup.subtract(gray.slice(k), k);
}

}  // namespace tomodem
