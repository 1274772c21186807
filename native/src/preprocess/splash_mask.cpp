// Splash mask: the voxels a bright splash lifts, for the sub-voxel refinement
// to leave out (tomodem/preprocess.hpp).
//
// Why a mask and not a robust fit: a splash is 35-70 gray over a glass/air
// contrast of 15-25 and often covers a fifth of a bead's edge shell. The
// edge fit then bends its whole model (blur width, fringe, levels) towards
// it; on the medium phantom the centre RMS of the beads was 2.2 um with
// splashes and 1.15 um without them (rings alone changed little). Fit
// residuals cannot find the blob once the fit has bent; the image can.
//
// A splash is a blob brighter than anything glass and its phase-contrast
// fringe produce. After a 1.5-voxel Gaussian the fringe (a thin shell at
// every edge) has lost most of its peak while a splash (1.5 voxels wide or
// more) keeps half of its own, so the level is set from the smoothed glass
// voxels themselves: their median plus 3.5 times the spread from the median
// to the 90th percentile, a quantile the splashes hardly move (on the medium
// phantom 176 gray with splashes, 175 without, where no voxel of the
// splash-free image reaches it; the 99th percentile moves from 168 to 178). Each bright component is taken as a
// blurred Gaussian blob: its peak A over the glass median and its size at
// the level give its width, and the mask is the ball where the blob still
// adds 2 gray.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "core/rank_value.hpp"
#include "tomodem/preprocess.hpp"

namespace tomodem {

namespace {

// The value of rank floor(q (n - 1)) of v (v is reordered).
double quantile(std::vector<float>& v, double q) {
    return rank_value<16>(v.data(), v.size(), static_cast<std::size_t>(q * double(v.size() - 1)));
}

}  // namespace

Volume<uint8_t> splash_mask(const Volume<float>& gray, const std::vector<uint8_t>* inside,
                            const std::vector<double>& threshold_per_slice, double residual_noise,
                            SplashMaskReport& rep, double scan_voxel_um) {
    rep = SplashMaskReport{};
    const Dims d = gray.dims();
    const Spacing s = gray.spacing();
    Volume<uint8_t> mask(d, s, 0);
    if (d.count() == 0 || threshold_per_slice.size() != d.nz) return mask;
    const double vox = std::min({s.x, s.y, s.z});
    // The smoothing (1.5 voxels) and the smallest blob (4 voxels) in scan
    // voxels, whatever the block mean: on a block-mean image 1.5 and 4 of
    // its own voxels smoothed and cut the smaller splashes away, and the
    // refinement fitted their edges (`medium` at 1/2: 46 splashes against
    // 179 at full scale, now 80; centre RMS 1.604 -> 1.424 um, seed 2 1.501
    // -> 1.462, `small` 1.353 -> 1.236; the paper's size at 1/4 0.178 ->
    // 0.102 um; at full scale the same bytes).
    const double scan = scan_voxel_um > 0 ? std::min(scan_voxel_um, vox) : vox;
    const double min_blob = std::max(1.0, std::ceil(4.0 * std::pow(scan / vox, 3)));
    Volume<float> sm = gaussian_filter(gray, 1.5 * scan);
    // The per-slice threshold follows the z drift; values are taken relative
    // to it so one level serves every slice.
    std::vector<double> shift(d.nz, 0.0);
    double mean_thr = 0;
    std::size_t finite = 0;
    for (double t : threshold_per_slice)
        if (std::isfinite(t)) mean_thr += t, ++finite;
    if (!finite) return mask;
    mean_thr /= double(finite);
    for (std::size_t k = 0; k < d.nz; ++k)
        shift[k] = std::isfinite(threshold_per_slice[k]) ? threshold_per_slice[k] - mean_thr : 0.0;
    for (std::size_t k = 0; k < d.nz; ++k) {
        float* sl = sm.slice(k);
        const auto sh = static_cast<float>(shift[k]);
        for (std::size_t p = 0; p < d.slice(); ++p) sl[p] -= sh;
    }
    auto value = [&](std::size_t p) { return sm.data()[p]; };
    auto in = [&](std::size_t p) { return !inside || (*inside)[p]; };

    // Glass voxels outside the mask, a deterministic sample.
    // (Every stride-th voxel of the volume: the quantiles need no more.)
    const std::size_t stride = std::max<std::size_t>(1, d.count() / 4000000);
    auto glass_quantiles = [&](double& p50, double& p90) {
        std::vector<float> sample;
        sample.reserve(d.count() / stride / 2 + 1);
        for (std::size_t p = 0; p < d.count(); p += stride)
            if (in(p) && !mask.data()[p] && value(p) > mean_thr) sample.push_back(value(p));
        if (sample.size() < 1000) return false;
        p50 = quantile(sample, 0.5), p90 = quantile(sample, 0.9);
        return true;
    };
    // Bright components (26-connected) above level, each painted as a ball.
    std::vector<uint8_t> done(d.count(), 0);
    std::vector<std::size_t> comp;
    auto paint = [&](double level, double p50) {
        std::fill(mask.values().begin(), mask.values().end(), uint8_t{0});
        std::fill(done.begin(), done.end(), uint8_t{0});
        rep.splashes = 0;
        rep.blobs.clear();
        const double t = level - p50;
        for (std::size_t p0 = 0; p0 < d.count(); ++p0) {
            if (done[p0] || !in(p0) || value(p0) <= level) continue;
            comp.assign(1, p0);
            done[p0] = 1;
            double peak = value(p0), cx = 0, cy = 0, cz = 0;
            for (std::size_t h = 0; h < comp.size(); ++h) {
                const std::size_t p = comp[h];
                const std::size_t i = p % d.nx, j = (p / d.nx) % d.ny, k = p / d.slice();
                cx += double(i), cy += double(j), cz += double(k);
                peak = std::max(peak, double(value(p)));
                for (int dz = -1; dz <= 1; ++dz)
                    for (int dy = -1; dy <= 1; ++dy)
                        for (int dx = -1; dx <= 1; ++dx) {
                            const auto ii = std::ptrdiff_t(i) + dx, jj = std::ptrdiff_t(j) + dy, kk = std::ptrdiff_t(k) + dz;
                            if (ii < 0 || jj < 0 || kk < 0 || ii >= std::ptrdiff_t(d.nx) || jj >= std::ptrdiff_t(d.ny) ||
                                kk >= std::ptrdiff_t(d.nz))
                                continue;
                            const std::size_t q = sm.index(std::size_t(ii), std::size_t(jj), std::size_t(kk));
                            if (!done[q] && in(q) && value(q) > level) done[q] = 1, comp.push_back(q);
                        }
            }
            // A few voxels at the level are the fringe's or the noise's, not a blob.
            if (double(comp.size()) < min_blob) continue;
            const double n = double(comp.size());
            cx /= n, cy /= n, cz /= n;
            // Gaussian blob A exp(-r^2 / 2 w^2): at the level its radius is
            // r_c = w sqrt(2 ln(A / t)); it adds 2 gray out to w sqrt(2 ln(A / 2)).
            const double A = peak - p50;
            const double rc = std::cbrt(3.0 * n / (4.0 * std::numbers::pi));  // voxels
            const double w = rc / std::sqrt(2.0 * std::max(0.05, std::log(A / t)));
            // Its margins (a scan voxel over the 2-gray radius, at most three
            // core radii and 2 scan voxels) in scan voxels too: in the
            // block-mean image's own, 2 to 4 times wider, the balls took
            // three quarters of some beads' edge shells, which then fell
            // back to the whole shell (`medium` at 1/2: mask voxels 47,301
            // -> 35,437, centre RMS 1.425 -> 1.409 um, seed 2 1.462 ->
            // 1.374, `small` 1.236 -> 1.228).
            const double sv = scan / vox;  // a scan voxel, in the image's voxels
            const double rm = std::min(3.0 * rc + 2.0 * sv, std::max(rc, w * std::sqrt(2.0 * std::log(std::max(A, 2.5) / 2.0))) + sv);
            ++rep.splashes;
            // The scan's own blob: the 1.5-scan-voxel smoothing and the
            // block mean (a box of one voxel less the scan's own) widened it
            // and lowered its peak as (sigma / width)^3.
            {
                const double wu = w * vox, sm_um = 1.5 * scan;
                const double s2 = std::max(0.25 * scan * scan, wu * wu - sm_um * sm_um - (vox * vox - scan * scan) / 12.0);
                const double su = std::sqrt(s2);
                rep.blobs.push_back({{(cx + 0.5) * s.x, (cy + 0.5) * s.y, (cz + 0.5) * s.z}, A * std::pow(wu / su, 3), su});
            }
            const auto lo = [](double c, double r) { return static_cast<std::ptrdiff_t>(std::floor(c - r)); };
            const auto hi = [](double c, double r) { return static_cast<std::ptrdiff_t>(std::ceil(c + r)); };
            const double sx = s.x / vox, sy = s.y / vox, sz = s.z / vox;  // radii are in units of the smallest voxel
            for (std::ptrdiff_t k = std::max<std::ptrdiff_t>(0, lo(cz, rm / sz)); k <= std::min<std::ptrdiff_t>(d.nz - 1, hi(cz, rm / sz)); ++k)
                for (std::ptrdiff_t j = std::max<std::ptrdiff_t>(0, lo(cy, rm / sy)); j <= std::min<std::ptrdiff_t>(d.ny - 1, hi(cy, rm / sy)); ++j)
                    for (std::ptrdiff_t i = std::max<std::ptrdiff_t>(0, lo(cx, rm / sx)); i <= std::min<std::ptrdiff_t>(d.nx - 1, hi(cx, rm / sx)); ++i) {
                        const double ex = (double(i) - cx) * sx, ey = (double(j) - cy) * sy, ez = (double(k) - cz) * sz;
                        if (ex * ex + ey * ey + ez * ez <= rm * rm) mask(std::size_t(i), std::size_t(j), std::size_t(k)) = 1;
                    }
        }
    };
    // Splashes lift the glass quantiles the level comes from (densely
    // splashed images): the level is taken again without the masked voxels
    // until it settles.
    double p50 = 0, p90 = 0, level = 0;
    for (int it = 0; it < 3; ++it) {
        if (!glass_quantiles(p50, p90)) break;
        const double next = std::max(p50 + 3.5 * (p90 - p50), p50 + 6.0 * residual_noise);
        if (it > 0 && std::abs(next - level) < 0.25) break;
        level = next;
        paint(level, p50);
    }
    rep.level = level;
    for (uint8_t v : mask.values()) rep.voxels += v;
    return mask;
}

}  // namespace tomodem
