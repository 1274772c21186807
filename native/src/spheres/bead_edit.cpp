// The bead editor's native work on one bead's block: split into K, merge of
// over-segmentation alone, re-fit of one bead; see tomodem/bead_edit.hpp.
#include "tomodem/bead_edit.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <utility>

#include "tomodem/distance.hpp"
#include "tomodem/preprocess.hpp"

namespace tomodem {

namespace {

std::size_t index_of(const BeadList& beads, std::int64_t id) {
    for (std::size_t b = 0; b < beads.size(); ++b)
        if (beads[b].id == id) return b;
    throw InvalidInput("bead id " + std::to_string(id) + " is not in the bead list");
}

double min_spacing(const Spacing& s) { return std::min({s.x, s.y, s.z}); }

std::string fmt(double v) {
    std::ostringstream o;
    o.precision(6);
    o << v;
    return o.str();
}

// Throws InvalidInput when the bead's centre is not inside [lo, hi) (um).
void check_inside(const Bead& b, const std::array<double, 3>& lo, const std::array<double, 3>& hi, const char* what) {
    for (int a = 0; a < 3; ++a)
        if (!(b.centre_um[a] >= lo[a] && b.centre_um[a] <= hi[a]))
            throw InvalidInput("bead " + std::to_string(b.id) + " lies outside the " + what + ": centre (" +
                               fmt(b.centre_um[0]) + ", " + fmt(b.centre_um[1]) + ", " + fmt(b.centre_um[2]) +
                               ") um, " + what + " " + fmt(lo[0]) + ".." + fmt(hi[0]) + " x " + fmt(lo[1]) + ".." +
                               fmt(hi[1]) + " x " + fmt(lo[2]) + ".." + fmt(hi[2]) + " um");
}

void check_bead_values(const Bead& b) {
    if (!(b.radius_um > 0) || !std::isfinite(b.radius_um) || !std::isfinite(b.centre_um[0]) ||
        !std::isfinite(b.centre_um[1]) || !std::isfinite(b.centre_um[2]))
        throw InvalidInput("bead " + std::to_string(b.id) + " has a non-finite centre or a non-positive radius");
}

std::array<double, 3> offset_um(const GrayBlock& g) {
    const Spacing& s = g.gray.spacing();
    return {g.origin[0] * s.x, g.origin[1] * s.y, g.origin[2] * s.z};
}

void block_extent(const GrayBlock& g, std::array<double, 3>& lo, std::array<double, 3>& hi) {
    const Spacing& s = g.gray.spacing();
    lo = offset_um(g);
    hi = {lo[0] + g.gray.nx() * s.x, lo[1] + g.gray.ny() * s.y, lo[2] + g.gray.nz() * s.z};
}

Bead shifted(Bead b, const std::array<double, 3>& o, double sign) {
    for (int a = 0; a < 3; ++a) b.centre_um[a] += sign * o[a];
    return b;
}

Container shifted(Container c, const std::array<double, 3>& o) {
    for (int a = 0; a < 3; ++a) {
        c.axis_point_um[a] -= o[a];
        c.bottom_point_um[a] -= o[a];
    }
    if (c.hole_center_um)
        for (int a = 0; a < 3; ++a) (*c.hole_center_um)[a] -= o[a];
    return c;
}

// Beads of the list (other than skip) whose sphere reaches into the block.
std::vector<std::size_t> beads_in_block(const BeadList& beads, const GrayBlock& g, std::size_t skip) {
    std::array<double, 3> lo, hi;
    block_extent(g, lo, hi);
    std::vector<std::size_t> out;
    for (std::size_t b = 0; b < beads.size(); ++b) {
        if (b == skip) continue;
        const Bead& q = beads[b];
        if (!(q.radius_um > 0) || !std::isfinite(q.radius_um)) continue;
        double d2 = 0;
        for (int a = 0; a < 3; ++a) {
            const double c = std::clamp(q.centre_um[a], lo[a], hi[a]);
            d2 += (q.centre_um[a] - c) * (q.centre_um[a] - c);
        }
        if (d2 <= q.radius_um * q.radius_um) out.push_back(b);
    }
    return out;
}

double ball_volume(double r) { return 4.0 / 3.0 * std::numbers::pi * r * r * r; }

// Relabels 1..n in the raster order of each label's first voxel (deterministic part order).
std::uint32_t relabel_raster(LabelVolume& L, std::uint32_t max_label) {
    std::vector<std::uint32_t> map(std::size_t(max_label) + 1, 0);
    std::uint32_t n = 0;
    for (auto& v : L.values()) {
        if (!v) continue;
        if (!map[v]) map[v] = ++n;
        v = map[v];
    }
    return n;
}

// K-means (Lloyd) of the voxels of `mask` (non-zero) into k clusters, seeds by
// farthest point from the centroid then from the seeds; ties to the lower
// index, so the result is deterministic. Writes labels 1..k into out.
void kmeans_split(const LabelVolume& mask, int k, LabelVolume& out) {
    const Dims d = mask.dims();
    const Spacing s = mask.spacing();
    std::vector<std::array<double, 3>> pts;
    std::vector<std::size_t> where;
    for (std::size_t kk = 0; kk < d.nz; ++kk)
        for (std::size_t j = 0; j < d.ny; ++j)
            for (std::size_t i = 0; i < d.nx; ++i)
                if (mask(i, j, kk)) {
                    pts.push_back({(i + 0.5) * s.x, (j + 0.5) * s.y, (kk + 0.5) * s.z});
                    where.push_back(mask.index(i, j, kk));
                }
    out = LabelVolume(d, s, 0u);
    if (pts.size() < std::size_t(k)) return;
    auto d2 = [](const std::array<double, 3>& a, const std::array<double, 3>& b) {
        return (a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]);
    };
    std::array<double, 3> mean{0, 0, 0};
    for (const auto& p : pts)
        for (int a = 0; a < 3; ++a) mean[a] += p[a] / double(pts.size());
    std::vector<std::array<double, 3>> centres;
    std::vector<double> nearest(pts.size(), std::numeric_limits<double>::infinity());
    std::array<double, 3> ref = mean;
    for (int c = 0; c < k; ++c) {
        std::size_t best = 0;
        double bd = -1;
        for (std::size_t p = 0; p < pts.size(); ++p) {
            const double v = c == 0 ? d2(pts[p], ref) : nearest[p];
            if (v > bd) bd = v, best = p;
        }
        centres.push_back(pts[best]);
        for (std::size_t p = 0; p < pts.size(); ++p) nearest[p] = std::min(nearest[p], d2(pts[p], pts[best]));
    }
    std::vector<int> assign(pts.size(), -1);
    for (int it = 0; it < 100; ++it) {
        bool changed = false;
        for (std::size_t p = 0; p < pts.size(); ++p) {
            int best = 0;
            double bd = d2(pts[p], centres[0]);
            for (int c = 1; c < k; ++c) {
                const double v = d2(pts[p], centres[c]);
                if (v < bd) bd = v, best = c;
            }
            if (assign[p] != best) assign[p] = best, changed = true;
        }
        if (!changed) break;
        std::vector<std::array<double, 3>> sum(k, {0, 0, 0});
        std::vector<double> n(k, 0);
        for (std::size_t p = 0; p < pts.size(); ++p) {
            for (int a = 0; a < 3; ++a) sum[assign[p]][a] += pts[p][a];
            n[assign[p]] += 1;
        }
        for (int c = 0; c < k; ++c)
            if (n[c] > 0)
                for (int a = 0; a < 3; ++a) centres[c][a] = sum[c][a] / n[c];
    }
    for (std::size_t p = 0; p < pts.size(); ++p) out.data()[where[p]] = static_cast<std::uint32_t>(assign[p] + 1);
}

// Refines the beads `targets` (block coordinates) on the block, each pass one
// refine_beads round with the neighbours held at their listed fits.
void refine_in_block(const GrayBlock& g, BeadList& targets, const BeadList& neighbours, RefineOptions ro,
                     const Progress& progress) {
    const int passes = std::max(1, ro.rounds);
    ro.rounds = 1;
    for (int p = 0; p < passes; ++p) {
        BeadList all = targets;
        all.insert(all.end(), neighbours.begin(), neighbours.end());
        refine_beads(g.gray, all, ro, progress.sub(double(p) / passes, double(p + 1) / passes));
        for (std::size_t t = 0; t < targets.size(); ++t) targets[t] = all[t];
    }
}

using Box = std::pair<std::array<std::ptrdiff_t, 3>, std::array<std::ptrdiff_t, 3>>;

Box box_about(const Bead& b, const Spacing& s, double reach_um) {
    Box box;
    const double sp[3] = {s.x, s.y, s.z};
    for (int a = 0; a < 3; ++a) {
        box.first[a] = static_cast<std::ptrdiff_t>(std::floor((b.centre_um[a] - reach_um) / sp[a]));
        box.second[a] = static_cast<std::ptrdiff_t>(std::ceil((b.centre_um[a] + reach_um) / sp[a]));
    }
    return box;
}

void check_in_image(const Bead& b, const TiffStackInfo& info, const Spacing& s) {
    check_inside(b, {0, 0, 0}, {info.dims.nx * s.x, info.dims.ny * s.y, info.dims.nz * s.z}, "image");
}


// Gray levels of the block from the bead list itself: glass in the cores of the
// listed beads (within half a radius of a centre), air away from every listed
// bead (beyond its radius + 2 voxels) and darker than the glass, since the
// container wall and plate are brighter than glass (Sec. III-A). A block of a
// few beads is too small for the wall detection of the whole image, and its
// bright wall would pull a plain isodata threshold above the glass. Returns
// {air, glass} medians, NaN when either sample is too small.
std::pair<double, double> levels_from_list(const GrayBlock& g, const BeadList& beads, const std::vector<std::size_t>& local) {
    const Spacing s = g.gray.spacing();
    const auto off = offset_um(g);
    const double vox = min_spacing(s);
    std::vector<float> glass, air;
    for (std::size_t k = 0; k < g.gray.nz(); ++k)
        for (std::size_t j = 0; j < g.gray.ny(); ++j)
            for (std::size_t i = 0; i < g.gray.nx(); ++i) {
                const double x = (i + 0.5) * s.x + off[0], y = (j + 0.5) * s.y + off[1], z = (k + 0.5) * s.z + off[2];
                bool core = false, near = false;
                for (std::size_t b : local) {
                    const Bead& q = beads[b];
                    const double d = std::hypot(x - q.centre_um[0], y - q.centre_um[1], z - q.centre_um[2]);
                    if (d < 0.5 * q.radius_um) core = true;
                    if (d < q.radius_um + 2 * vox) near = true;
                }
                if (core) glass.push_back(g.gray(i, j, k));
                else if (!near) air.push_back(g.gray(i, j, k));
            }
    auto median = [](std::vector<float>& v) {
        std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
        return double(v[v.size() / 2]);
    };
    const double nan = std::numeric_limits<double>::quiet_NaN();
    if (glass.size() < 27 || air.size() < 27) return {nan, nan};
    const double gl = median(glass);
    std::erase_if(air, [gl](float v) { return v >= gl; });
    if (air.size() < 27) return {nan, nan};
    return {median(air), gl};
}

// The inclusive voxel box [lo, hi] clipped to an image of dims d, as unsigned
// corners; a box wholly outside the image is an error.
std::pair<std::array<std::size_t, 3>, std::array<std::size_t, 3>> clamp_block(const Dims& d, std::array<std::ptrdiff_t, 3> lo,
                                                                              std::array<std::ptrdiff_t, 3> hi) {
    const std::size_t n[3] = {d.nx, d.ny, d.nz};
    std::array<std::size_t, 3> a{}, b{};
    for (int q = 0; q < 3; ++q) {
        lo[q] = std::max<std::ptrdiff_t>(lo[q], 0);
        hi[q] = std::min<std::ptrdiff_t>(hi[q], static_cast<std::ptrdiff_t>(n[q]) - 1);
        if (lo[q] > hi[q]) throw InvalidInput("the block to read lies outside the image");
        a[q] = static_cast<std::size_t>(lo[q]), b[q] = static_cast<std::size_t>(hi[q]);
    }
    return {a, b};
}

}  // namespace

GrayBlock read_gray_block(TiffSlabReader& reader, const Spacing& spacing, std::array<std::ptrdiff_t, 3> lo,
                          std::array<std::ptrdiff_t, 3> hi) {
    const Dims d = reader.info().dims;
    const auto [a, b] = clamp_block(d, lo, hi);
    GrayBlock g;
    g.origin = a;
    g.gray = Volume<float>(Dims{b[0] - a[0] + 1, b[1] - a[1] + 1, b[2] - a[2] + 1}, spacing, 0.0f);
    // A few slices at a time: the slab buffer holds whole slices, the block only its box.
    const std::size_t chunk = std::max<std::size_t>(1, std::min<std::size_t>(8, (64u << 20) / std::max<std::size_t>(1, d.slice() * 4)));
    Volume<float> slab;
    for (std::size_t k = a[2]; k <= b[2]; k += chunk) {
        const std::size_t c = std::min(chunk, b[2] + 1 - k);
        reader.read_slab<float>(k, c, slab);
        for (std::size_t q = 0; q < c; ++q)
            for (std::size_t j = a[1]; j <= b[1]; ++j) {
                const float* row = slab.data() + slab.index(a[0], j, q);
                std::copy(row, row + g.gray.nx(), g.gray.data() + g.gray.index(0, j - a[1], k + q - a[2]));
            }
    }
    return g;
}

template <class T>
GrayBlock crop_gray_block(const Volume<T>& gray, std::array<std::ptrdiff_t, 3> lo, std::array<std::ptrdiff_t, 3> hi) {
    const auto [a, b] = clamp_block(gray.dims(), lo, hi);
    GrayBlock g;
    g.origin = a;
    g.gray = Volume<float>(Dims{b[0] - a[0] + 1, b[1] - a[1] + 1, b[2] - a[2] + 1}, gray.spacing(), 0.0f);
    for (std::size_t k = a[2]; k <= b[2]; ++k)
        for (std::size_t j = a[1]; j <= b[1]; ++j) {
            const T* row = gray.data() + gray.index(a[0], j, k);
            std::copy(row, row + g.gray.nx(), g.gray.data() + g.gray.index(0, j - a[1], k - a[2]));
        }
    return g;
}
template GrayBlock crop_gray_block(const Volume<uint8_t>&, std::array<std::ptrdiff_t, 3>, std::array<std::ptrdiff_t, 3>);
template GrayBlock crop_gray_block(const Volume<uint16_t>&, std::array<std::ptrdiff_t, 3>, std::array<std::ptrdiff_t, 3>);
template GrayBlock crop_gray_block(const Volume<float>&, std::array<std::ptrdiff_t, 3>, std::array<std::ptrdiff_t, 3>);

Box split_block_box(const Bead& b, const Spacing& s, const SplitOptions& o) {
    return box_about(b, s, o.block_radii * b.radius_um + 6 * min_spacing(s));
}

SplitResult split_bead(const GrayBlock& g, const BeadList& beads, std::int64_t id, int k, const SplitOptions& opt,
                       const Progress& progress) {
    const std::size_t ti = index_of(beads, id);
    const Bead& t = beads[ti];
    const std::string who = "split of bead " + std::to_string(id) + " into " + std::to_string(k);
    if (k < 2) throw InvalidInput(who + ": k must be at least 2");
    check_bead_values(t);
    if (g.gray.size() == 0) throw InvalidInput(who + ": the gray block is empty");
    std::array<double, 3> lo, hi;
    block_extent(g, lo, hi);
    check_inside(t, lo, hi, "image");
    const Spacing s = g.gray.spacing();
    const double vox = min_spacing(s);
    const auto off = offset_um(g);
    const double part_r = t.radius_um / std::cbrt(double(k));
    if (part_r < 1.5 * vox)
        throw InvalidInput(who + ": parts of radius " + fmt(part_r) + " um would be smaller than 1.5 voxels");

    // 1. The block alone: binary, exact distance map.
    const auto others = beads_in_block(beads, g, ti);
    PreprocessOptions po;
    po.exclude_wall = false;
    po.layer_um = 0;  // one threshold: the block is a few beads high
    po.bead_radius_um = part_r;
    if (opt.container) po.container = shifted(*opt.container, off);
    std::vector<std::size_t> local = others;
    local.push_back(ti);
    const auto [air, glass] = levels_from_list(g, beads, local);
    if (std::isfinite(air) && glass > air) {
        po.threshold = 0.5 * (air + glass);
        // The denoising width preprocess would choose for this contrast: a
        // residual noise of a tenth of it (see preprocess.cpp).
        const double noise = estimate_noise_sigma(g.gray);
        const double want = std::pow(12.0 * noise / (std::pow(4 * std::numbers::pi, 0.75) * (glass - air)), 2.0 / 3.0);
        po.sigma_um = std::clamp(want, 1.0, 3.0) * vox;
        po.noise_sigma = noise;
    }
    const auto pre = preprocess(g.gray, po, progress.sub(0.0, 0.25, "split: preprocess"));
    Volume<uint8_t> bin = pre.binary;
    if (std::isfinite(air) && glass > air) {
        // The wall, the plate and the hole tube are brighter than glass: those
        // voxels and their blurred edge (2 sigma + 1 voxel) are no bead's glass.
        const Volume<float> sm = gaussian_filter(g.gray, po.sigma_um);
        const float bright = static_cast<float>(glass + (glass - air));
        Volume<uint8_t> dim(sm.dims(), s, 255);
        bool any = false;
        for (std::size_t p = 0; p < sm.size(); ++p)
            if (sm.data()[p] > bright) dim.data()[p] = 0, any = true;
        if (any) {
            const Volume<float> to_bright = distance_map(dim);
            const float margin = static_cast<float>(2 * po.sigma_um + vox);
            for (std::size_t p = 0; p < bin.size(); ++p)
                if (to_bright.data()[p] <= margin) bin.data()[p] = 0;
        }
    }
    if (std::none_of(bin.values().begin(), bin.values().end(), [](uint8_t v) { return v != 0; }))
        throw InvalidInput(who + ": the region of the bead holds no glass (empty region)");
    if (!has_background(bin)) throw InvalidInput(who + ": the region of the bead is glass throughout (no air to cut along)");
    const Volume<float> D = distance_map(bin);
    progress.report(0.35);

    // Which bead of the list each glass voxel belongs to: the nearest in units
    // of radius (none beyond assign_max radii); the bead's voxels are its own.
    const Dims bd = bin.dims();
    LabelVolume own(bd, s, 0u);
    std::uint64_t own_n = 0;
    for (std::size_t kk = 0; kk < bd.nz; ++kk)
        for (std::size_t j = 0; j < bd.ny; ++j)
            for (std::size_t i = 0; i < bd.nx; ++i) {
                if (!bin(i, j, kk)) continue;
                const double x = (i + 0.5) * s.x + off[0], y = (j + 0.5) * s.y + off[1], z = (kk + 0.5) * s.z + off[2];
                auto nd = [&](const Bead& q) {
                    return std::hypot(x - q.centre_um[0], y - q.centre_um[1], z - q.centre_um[2]) / q.radius_um;
                };
                const double dt = nd(t);
                if (!(dt < opt.assign_max)) continue;
                bool mine = true;
                for (std::size_t o : others)
                    if (nd(beads[o]) < dt) {
                        mine = false;
                        break;
                    }
                if (mine) own(i, j, kk) = 1, ++own_n;
            }
    const double own_volume = double(own_n) * s.x * s.y * s.z;
    if (own_volume < 0.2 * ball_volume(t.radius_um))
        throw InvalidInput(who + ": the region of the bead holds " + fmt(own_volume / ball_volume(t.radius_um) * 100) +
                           " % of its volume in glass (empty region)");

    // 2. Watershed with a decreasing h until the regions that are mostly the
    //    bead's own voxels number k (regions that are mostly a neighbour's are
    //    the neighbour's, however their centroid falls).
    SplitResult res;
    res.report.block = g.gray.dims();
    LabelVolume parts;
    const double fractions[] = {0.6, 0.45, 0.35, 0.27, 0.2, 0.15, 0.11, 0.08, 0.06, 0.04, 0.03, 0.02};
    int step = 0;
    for (double f : fractions) {
        progress.report(0.35 + 0.35 * double(step++) / std::size(fractions));
        WatershedOptions wo;
        wo.h_um = f * part_r;
        const auto ws = watershed(D, wo);
        std::vector<std::uint64_t> total(std::size_t(ws.count) + 1, 0), mine(std::size_t(ws.count) + 1, 0);
        for (std::size_t p = 0; p < ws.labels.size(); ++p) {
            const std::uint32_t l = ws.labels.data()[p];
            if (!l) continue;
            ++total[l];
            mine[l] += own.data()[p];
        }
        std::vector<std::uint8_t> keep(std::size_t(ws.count) + 1, 0);
        std::size_t n_ok = 0;
        for (std::uint32_t l = 1; l <= ws.count; ++l)
            if (2 * mine[l] > total[l] && double(total[l]) >= opt.min_part_fraction * double(own_n) / k)
                keep[l] = 1, ++n_ok;
        if (n_ok == std::size_t(k)) {
            parts = ws.labels;
            for (auto& v : parts.values()) v = keep[v] ? v : 0;
            relabel_raster(parts, ws.count);
            res.report.method = "watershed";
            res.report.h_um = wo.h_um;
            break;
        }
        if (n_ok > std::size_t(k)) break;  // h cuts it into more than k: fall back to K-means
    }
    if (parts.size() == 0) {
        kmeans_split(own, k, parts);
        relabel_raster(parts, std::uint32_t(k));
        res.report.method = "k-means";
    }
    progress.report(0.7);

    // 3. Each part's volume-equivalent sphere; all must be plausible beads.
    const auto st = region_statistics(parts, D);
    double total = 0;
    for (const auto& r : st) total += r.volume_um3;
    std::string sizes;
    bool ok = st.size() == std::size_t(k);
    for (const auto& r : st) {
        sizes += (sizes.empty() ? "" : ", ") + fmt(r.volume_um3);
        if (r.volume_um3 < opt.min_part_fraction * total / k || r.r_eq_um < 1.5 * vox) ok = false;
    }
    if (!ok)
        throw InvalidInput(who + ": the region does not hold " + std::to_string(k) + " plausible beads (part volumes " +
                           (sizes.empty() ? std::string("none") : sizes) + " um^3)");
    BeadList out;
    std::int64_t next = 0;
    for (const Bead& b : beads) next = std::max(next, b.id);
    for (std::size_t p = 0; p < st.size(); ++p) {
        Bead b;
        b.id = p == 0 ? t.id : ++next;
        b.centre_um = st[p].centroid_um;  // block coordinates until the end
        b.radius_um = st[p].r_eq_um;
        b.status = BeadStatus::Split;
        b.quality = -1;
        out.push_back(b);
    }

    // 4. Refinement against the gray block, the neighbours held.
    if (opt.refine) {
        BeadList nb;
        for (std::size_t o : others) nb.push_back(shifted(beads[o], off, -1));
        RefineOptions ro = opt.refine_options;
        if (ro.container) ro.container = shifted(*ro.container, off);
        else if (opt.container) ro.container = shifted(*opt.container, off);
        if (!(ro.detection_voxel_um > 0)) ro.detection_voxel_um = vox;
        BeadList fitted = out;
        refine_in_block(g, fitted, nb, ro, progress.sub(0.7, 1.0, "split: refine"));
        for (std::size_t p = 0; p < out.size(); ++p)
            if (fitted[p].quality >= 0) out[p] = fitted[p], ++res.report.refined;
    }
    for (Bead& b : out) b = shifted(b, off, +1);
    res.parts = std::move(out);
    progress.report(1.0);
    return res;
}

SplitResult split_bead_from_tiff(const std::string& path, const Spacing& spacing, const BeadList& beads,
                                 std::int64_t id, int k, const SplitOptions& opt, const Progress& progress) {
    const Bead& t = beads[index_of(beads, id)];
    if (k < 2) throw InvalidInput("split of bead " + std::to_string(id) + " into " + std::to_string(k) + ": k must be at least 2");
    check_bead_values(t);
    TiffSlabReader reader(path);
    try {
        check_in_image(t, reader.info(), spacing);
    } catch (const InvalidInput& e) {
        throw InvalidInput(path + ": " + e.what());
    }
    const auto [lo, hi] = split_block_box(t, spacing, opt);
    return split_bead(read_gray_block(reader, spacing, lo, hi), beads, id, k, opt, progress);
}

MergeResult merge_over_segmentation(LabelVolume& labels, const Volume<float>& dist, const BeadList* beads,
                                    const SphereFitOptions& options, const Progress& progress) {
    SphereFitOptions o = options;
    o.split = false;
    const LabelVolume before = labels;
    SphereFitResult fit = fit_spheres(labels, dist, o, progress);
    // The original labels in each final region.
    std::vector<std::vector<std::uint32_t>> members(fit.beads.size() + 1);
    for (std::size_t p = 0; p < labels.size(); ++p) {
        const std::uint32_t v = labels.data()[p];
        if (!v) continue;
        auto& m = members[v];
        const std::uint32_t l = before.data()[p];
        if (std::find(m.begin(), m.end(), l) == m.end()) m.push_back(l);
    }
    MergeResult res;
    res.report.regions = fit.report.regions;
    std::vector<std::uint32_t> group_of_label;  // original label -> final label of a merged group
    for (std::size_t v = 1; v < members.size(); ++v) {
        if (members[v].size() < 2) continue;
        ++res.report.groups;
        for (std::uint32_t l : members[v]) {
            if (l >= group_of_label.size()) group_of_label.resize(std::size_t(l) + 1, 0);
            group_of_label[l] = static_cast<std::uint32_t>(v);
        }
    }
    if (!beads) {
        for (std::size_t v = 1; v < members.size(); ++v)
            if (members[v].size() > 1) res.report.removed += members[v].size() - 1;
        res.beads = std::move(fit.beads);
        return res;
    }
    auto group = [&](std::int64_t id) -> std::uint32_t {
        return id > 0 && std::uint64_t(id) < group_of_label.size() ? group_of_label[std::size_t(id)] : 0;
    };
    // The id a merged group keeps: the smallest id of the list among its labels.
    std::vector<std::int64_t> keep_id(members.size(), 0);
    for (const Bead& b : *beads) {
        const std::uint32_t v = group(b.id);
        if (v && (keep_id[v] == 0 || b.id < keep_id[v])) keep_id[v] = b.id;
    }
    std::vector<std::uint8_t> emitted(members.size(), 0);
    for (const Bead& b : *beads) {
        const std::uint32_t v = group(b.id);
        if (!v) {
            res.beads.push_back(b);
            continue;
        }
        if (emitted[v]) {
            ++res.report.removed;
            continue;
        }
        emitted[v] = 1;
        Bead m = fit.beads[v - 1];
        m.id = keep_id[v];
        res.beads.push_back(m);
    }
    return res;
}

Box refine_block_box(const Bead& b, const Spacing& s, const RefineOptions& o) {
    const double vox = min_spacing(s);
    const double w0 = o.shell_um > 0 ? o.shell_um : 3.0 * vox + 1.5 * std::max(vox, o.detection_voxel_um);
    // What refine reaches: the bead's largest shell with room for the fit to move.
    return box_about(b, s, 1.35 * b.radius_um + 2 * w0 + 6 * vox);
}

RefineReport refine_one_bead(const GrayBlock& g, BeadList& beads, std::int64_t id, const RefineOptions& opt,
                             const Progress& progress) {
    const std::size_t ti = index_of(beads, id);
    Bead& t = beads[ti];
    check_bead_values(t);
    if (g.gray.size() == 0) throw InvalidInput("refine of bead " + std::to_string(id) + ": the gray block is empty");
    std::array<double, 3> lo, hi;
    block_extent(g, lo, hi);
    check_inside(t, lo, hi, "image");
    const auto off = offset_um(g);
    BeadList nb;
    for (std::size_t o : beads_in_block(beads, g, ti)) nb.push_back(shifted(beads[o], off, -1));
    RefineOptions ro = opt;
    if (ro.container) ro.container = shifted(*ro.container, off);
    BeadList one{shifted(t, off, -1)};
    const Bead start = one[0];
    refine_in_block(g, one, nb, ro, progress);
    RefineReport rep;
    const Bead& f = one[0];
    const bool moved = f.centre_um != start.centre_um || f.radius_um != start.radius_um || f.quality != start.quality;
    if (moved) {
        rep.refined = 1;
        rep.mean_shift_um = std::hypot(f.centre_um[0] - start.centre_um[0], f.centre_um[1] - start.centre_um[1],
                                       f.centre_um[2] - start.centre_um[2]);
        rep.mean_dr_um = f.radius_um - start.radius_um;
        t = shifted(f, off, +1);
    } else {
        rep.failed = 1;
    }
    progress.report(1.0);
    return rep;
}

RefineReport refine_one_bead_from_tiff(const std::string& path, const Spacing& spacing, BeadList& beads,
                                       std::int64_t id, const RefineOptions& opt, const Progress& progress) {
    const Bead& t = beads[index_of(beads, id)];
    check_bead_values(t);
    TiffSlabReader reader(path);
    try {
        check_in_image(t, reader.info(), spacing);
    } catch (const InvalidInput& e) {
        throw InvalidInput(path + ": " + e.what());
    }
    const auto [lo, hi] = refine_block_box(t, spacing, opt);
    return refine_one_bead(read_gray_block(reader, spacing, lo, hi), beads, id, opt, progress);
}

}  // namespace tomodem
