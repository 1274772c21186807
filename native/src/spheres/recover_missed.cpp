// Missed beads: detection-binary glass that no refined bead covers
// (tomodem/spheres.hpp, uncovered_glass_candidates).
//
// Why after the refinement: at 5 detection voxels of radius (`medium` at
// 1/2) the watershed can give two touching beads one region, which
// fit_spheres then trims to one sphere; the other bead's glass stays in the
// binary with no region (5 of the 7 beads `medium` missed at 1/2, seed 1).
// Before the refinement that glass is hard to tell from the trimmed rims of
// found beads (pieces of the same size, 0.6 of a bead), since the fits there
// are the regions' own; once the beads are refined, a bead covers its glass
// to within a voxel, and what is left in bead-sized pieces is a bead no one
// found.
#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <vector>

#include "preprocess/components.hpp"
#include "spheres/list_stats.hpp"
#include "tomodem/distance.hpp"
#include "tomodem/spheres.hpp"

namespace tomodem {

BeadList uncovered_glass_candidates(const Volume<uint8_t>& binary, const BeadList& beads, double reference_radius_um,
                                    double min_fraction, const Volume<uint8_t>* bright_glass) {
    BeadList out;
    const Dims d = binary.dims();
    const Spacing s = binary.spacing();
    if (d.count() == 0 || !(reference_radius_um > 0)) return out;
    const bool bright = bright_glass && bright_glass->dims() == d;
    if (bright_glass && !bright) return out;
    const double margin = std::max({s.x, s.y, s.z});  // one detection voxel
    std::vector<uint8_t> left(binary.values().begin(), binary.values().end());
    if (bright)
        for (std::size_t p = 0; p < left.size(); ++p) left[p] = left[p] ? 1 : bright_glass->data()[p] ? 2 : 0;
    for (const Bead& b : beads) {
        const double r = b.radius_um + margin;
        if (!(r > 0) || !std::isfinite(r)) continue;
        const double c[3] = {b.centre_um[0], b.centre_um[1], b.centre_um[2]}, sp[3] = {s.x, s.y, s.z};
        const std::size_t n[3] = {d.nx, d.ny, d.nz};
        std::size_t lo[3], hi[3];
        bool empty = false;
        for (int a = 0; a < 3; ++a) {
            const double l = std::ceil((c[a] - r) / sp[a] - 0.5), h = std::floor((c[a] + r) / sp[a] - 0.5);
            if (h < 0 || l > double(n[a]) - 1 || h < l) empty = true;
            lo[a] = static_cast<std::size_t>(std::max(0.0, l));
            hi[a] = static_cast<std::size_t>(std::min(double(n[a]) - 1, std::max(0.0, h)));
        }
        if (empty) continue;
        for (std::size_t k = lo[2]; k <= hi[2]; ++k)
            for (std::size_t j = lo[1]; j <= hi[1]; ++j) {
                const double dz = (double(k) + 0.5) * s.z - c[2], dy = (double(j) + 0.5) * s.y - c[1];
                const double q = r * r - dy * dy - dz * dz;
                if (q < 0) continue;
                uint8_t* row = left.data() + binary.index(0, j, k);
                for (std::size_t i = lo[0]; i <= hi[0]; ++i) {
                    const double dx = (double(i) + 0.5) * s.x - c[0];
                    if (dx * dx <= q) row[i] = 0;
                }
            }
    }
    const double bead_voxels = 4.0 / 3.0 * std::numbers::pi * std::pow(reference_radius_um, 3) / (s.x * s.y * s.z);
    const double min_voxels = std::max(8.0, min_fraction * bead_voxels);
    // 6-connected pieces of what is left (preprocess's run labelling); each
    // piece's root is its first run in raster order, so the candidates come
    // in the order of their first voxels.
    const Components c = label_components(
        d, [&](std::size_t p) { return left[p] != 0; }, [](std::size_t) { return false; }, false);
    // Per root run: its bounding box (index lo, hi per axis) and, with
    // bright_glass, whether it holds bright glass.
    std::vector<uint8_t> has_bright(bright ? c.runs.size() : 0, 0);
    std::vector<std::array<std::uint32_t, 6>> box(c.runs.size(), {~0u, ~0u, ~0u, 0u, 0u, 0u});
    for (std::size_t r = 0; r + 1 < c.row_first.size(); ++r) {
        for (std::size_t t = c.row_first[r]; t < c.row_first[r + 1]; ++t) {
            const Run& run = c.runs[t];
            const std::uint32_t root = c.root[t];
            if (bright && !has_bright[root]) {
                const uint8_t* row = left.data() + r * d.nx;
                has_bright[root] = std::find(row + run.a, row + run.b + 1, uint8_t{2}) != row + run.b + 1;
            }
            auto& bx = box[root];
            const std::uint32_t lo[3] = {run.a, std::uint32_t(r % d.ny), std::uint32_t(r / d.ny)};
            const std::uint32_t hi[3] = {run.b, lo[1], lo[2]};
            for (int a = 0; a < 3; ++a) bx[a] = std::min(bx[a], lo[a]), bx[3 + a] = std::max(bx[3 + a], hi[a]);
        }
    }
    // A candidate starts at its piece's largest inscribed ball (the paper's
    // fit), its radius within 0.6-1 of the reference (a piece is at least a
    // fifth of a bead: 0.585). The piece's centroid started `small`'s 146, a
    // bead with a splash on it, 65 um off (its fit went 83 um off), and
    // `medium` seed 4's 509 133 um off, beside a neighbour's rim (its fit
    // overlapped the neighbour); on seeds 1-2 the ball finds the same beads.
    //
    // Two beads nobody found can touch and leave one piece, whose centroid
    // lies between them (`medium` seed 3 at 1/2: 345 and 424, the start 243
    // um from either, and the fit failed). With apart, the piece is taken
    // apart ball by ball: its largest inscribed ball, then, with the glass
    // within a reference radius of it set aside, the next, while one of at
    // least half a radius is left. The bright glass's pieces are long: the
    // wall's fringe, grown, joins the beads along the wall into one.
    auto peel = [&](std::size_t t, bool apart, BeadList& parts) {
        const auto& bx = box[t];
        // One voxel of air around the piece, so the ball stays inside it.
        const Dims bd{bx[3] - bx[0] + 3, bx[4] - bx[1] + 3, bx[5] - bx[2] + 3};
        Volume<uint8_t> piece(bd, s, 0);
        for (std::size_t k = bx[2]; k <= bx[5]; ++k)
            for (std::size_t j = bx[1]; j <= bx[4]; ++j) {
                const std::size_t r = k * d.ny + j;
                for (std::size_t u = c.row_first[r]; u < c.row_first[r + 1]; ++u) {
                    if (c.root[u] != t) continue;
                    uint8_t* row = piece.data() + piece.index(c.runs[u].a - bx[0] + 1, j - bx[1] + 1, k - bx[2] + 1);
                    std::fill(row, row + (c.runs[u].b - c.runs[u].a + 1), uint8_t{255});
                }
            }
        auto centre_of = [&](std::size_t i, std::size_t j, std::size_t k) {
            return Vec3{(double(i + bx[0]) - 0.5) * s.x, (double(j + bx[1]) - 0.5) * s.y, (double(k + bx[2]) - 0.5) * s.z};
        };
        const int most = apart ? static_cast<int>(std::ceil(double(c.size[t]) / (0.5 * bead_voxels))) : 1;
        for (int m = 0; m < most; ++m) {
            const Volume<float> dist = distance_map(piece);
            const auto it = std::max_element(dist.values().begin(), dist.values().end());
            if (it == dist.values().end() || !(*it > 0) || (m > 0 && *it < 0.5 * reference_radius_um)) break;
            const std::size_t q = static_cast<std::size_t>(it - dist.values().begin());
            Bead b;
            b.centre_um = centre_of(q % bd.nx, (q / bd.nx) % bd.ny, q / (bd.nx * bd.ny));
            b.radius_um = std::clamp(double(*it), 0.6 * reference_radius_um, reference_radius_um);
            b.status = BeadStatus::Auto;
            parts.push_back(b);
            if (m + 1 == most) break;
            const double cut = reference_radius_um * reference_radius_um;
            for (std::size_t k = 0; k < bd.nz; ++k)
                for (std::size_t j = 0; j < bd.ny; ++j)
                    for (std::size_t i = 0; i < bd.nx; ++i) {
                        const Vec3 p = centre_of(i, j, k);
                        const double dx = p[0] - b.centre_um[0], dy = p[1] - b.centre_um[1], dz = p[2] - b.centre_um[2];
                        if (dx * dx + dy * dy + dz * dz <= cut) piece.data()[piece.index(i, j, k)] = 0;
                    }
        }
    };
    for (std::size_t t = 0; t < c.runs.size(); ++t) {
        if (c.root[t] != t || double(c.size[t]) < min_voxels) continue;
        if (bright && !has_bright[t]) continue;
        peel(t, double(c.size[t]) > 1.2 * bead_voxels, out);
    }
    return out;
}

std::size_t recover_missed(BeadList& beads, RefineReport& refined, const Volume<uint8_t>& binary,
                           double reference_radius_um, double max_overlap, const RefineOptions& options,
                           const std::function<RefineReport(BeadList&, const RefineOptions&)>& refine,
                           const Volume<uint8_t>* bright_glass, std::size_t* replaced_out) {
    if (refined.interior_level.size() != beads.size()) return 0;
    // A candidate whose inside is far brighter than the beads' (more than
    // their glass/air contrast above their median inside) is a splash, not a
    // bead: glass is glass. On `medium` such fits read 216-221 gray for
    // beads at 161 over air at 145; a bead under a splash, whose splash is
    // modelled beside it, 171.
    const double inside = median_of_finite(refined.interior_level), outside = median_of_finite(refined.exterior_level);
    const double brightest = std::isfinite(inside) && std::isfinite(outside) && inside > outside
                                 ? inside + (inside - outside)
                                 : std::numeric_limits<double>::infinity();
    // An oversized fit (radius over the list's median plus 4 robust sigma):
    // several beads fitted as one, whose glass the recovery finds as theirs.
    // Strong rings merged six beads of the ring-20 `medium` at 1/1 into one
    // region, refined to 484 um for the median's 272; the recovery fitted
    // four of them to within 3 um, but each overlapped it. A candidate that
    // overlaps one is kept, and the oversized fit goes instead. On the
    // other phantoms no final fit is that large.
    std::vector<std::int64_t> oversized;
    if (beads.size() >= 10) {
        const RadiusSpread radii = radius_spread(beads);
        const double limit = radii.median + 4.0 * radii.sigma;
        for (const Bead& b : beads)
            if (b.radius_um > limit) oversized.push_back(b.id);
    }
    auto is_oversized = [&](const Bead& b) { return std::find(oversized.begin(), oversized.end(), b.id) != oversized.end(); };
    std::size_t added = 0, replaced = 0;
    // One pass: the candidates fitted beside the beads of the list, held;
    // with must_touch, kept only touching one of them.
    auto fit_candidates = [&](const BeadList& cand, bool must_touch) {
        if (cand.empty()) return;
        const std::size_t n0 = beads.size();
        std::int64_t next_id = 0;
        for (const Bead& b : beads) next_id = std::max(next_id, b.id);
        for (Bead c : cand) c.id = ++next_id, beads.push_back(c);
        RefineOptions o = options;
        o.held = &refined;  // the found beads stay as they are, the candidates' neighbours
        // The held beads do not move, so a candidate needs no rounds for its
        // neighbours to settle: one from its start and the last (`medium` at
        // 1/2: 0.097 -> 0.087 s, the same fits to the third digit).
        o.rounds = std::min(o.rounds, 2);
        const RefineReport r = refine(beads, o);
        // A candidate the refinement could not fit (no glass/air edge near it)
        // keeps its start values and NaN levels: not a bead. One that slid onto
        // a bead already in the list (or onto an earlier candidate) is that
        // bead again: left out here, so that the overlap rule after it cannot
        // remove the found bead instead (`small` at full scale lost 2 of 299 so).
        BeadList kept(beads.begin(), beads.begin() + static_cast<std::ptrdiff_t>(n0));
        auto overlap_too_much = [&](const Bead& c, const Bead& k) {
            return overlap_um(c, k) > max_overlap * std::min(c.radius_um, k.radius_um);
        };
        auto overlaps = [&](const Bead& c) {
            for (const Bead& k : kept)
                if (!is_oversized(k) && overlap_too_much(c, k)) return true;
            return false;
        };
        // Beads rest on their neighbours: within a tenth of a radius
        // (`medium`'s beads touch to 2 um, `small`'s 146 at 2 um; splashes
        // in the air above the pile, fitted as balls, lie 220-480 um from any).
        auto touches = [&](const Bead& c) {
            for (const Bead& k : kept)
                if (overlap_um(c, k) > -0.1 * reference_radius_um) return true;
            return false;
        };
        for (std::size_t b = n0; b < beads.size(); ++b) {
            if (!(b < r.interior_level.size() && std::isfinite(r.interior_level[b]))) continue;
            if (r.interior_level[b] > brightest || overlaps(beads[b])) continue;
            if (must_touch && !touches(beads[b])) continue;
            kept.push_back(beads[b]);
            refined.interior_level.push_back(r.interior_level[b]);
            refined.exterior_level.push_back(r.exterior_level[b]);
            refined.blur_um.push_back(r.blur_um[b]);
            refined.fringe_gray.push_back(r.fringe_gray[b]);
        }
        refined.refined += kept.size() - n0;
        added += kept.size() - n0;
        // The oversized fits a kept candidate overlaps go, their levels with them.
        std::vector<uint8_t> gone(kept.size(), 0);
        for (std::size_t k = 0; k < n0; ++k)
            if (is_oversized(kept[k]))
                for (std::size_t c = n0; c < kept.size(); ++c)
                    if (overlap_too_much(kept[c], kept[k])) gone[k] = 1;
        const auto went = static_cast<std::size_t>(std::count(gone.begin(), gone.end(), uint8_t{1}));
        if (went) {
            replaced += went;
            erase_levels(refined, gone);
            std::size_t w = 0;
            for (std::size_t b = 0; b < kept.size(); ++b)
                if (!gone[b]) kept[w++] = kept[b];
            kept.resize(w);
        }
        beads = std::move(kept);
    };
    fit_candidates(uncovered_glass_candidates(binary, beads, reference_radius_um), false);
    // The glass an oversized fit that went covered: its beads the first
    // candidates did not reach (ring-20 `medium` at 1/1: the bead the fit
    // sat on).
    if (replaced) fit_candidates(uncovered_glass_candidates(binary, beads, reference_radius_um), false);
    // Then the beads under a splash (at the wall, or joined to the wall or
    // the plate by the exclusion's growth): the bright exclusion took most
    // of their glass with the splash (`small`'s bead 146: 309 of its
    // 1435 voxels stayed, too few for a bead). After the first pass, whose
    // beads now cover their glass and whose failed fits no longer lie beside
    // these candidates (fitted together, one such took `small` seed 2's bead
    // 75 to 172 um for its 243 at 1/2). Only those that start within half a
    // radius of a found bead are fitted (the touching rule, with room for a
    // start a splash's width off): a splash in the air cost the refinement
    // as much as a bead beside a splash.
    if (bright_glass && bright_glass->size()) {
        BeadList near;
        for (const Bead& c : uncovered_glass_candidates(binary, beads, reference_radius_um, 0.2, bright_glass))
            if (std::any_of(beads.begin(), beads.end(),
                            [&](const Bead& k) { return overlap_um(c, k) > -0.5 * reference_radius_um; }))
                near.push_back(c);
        fit_candidates(near, true);
    }
    if (replaced_out) *replaced_out = replaced;
    return added;
}

}  // namespace tomodem
