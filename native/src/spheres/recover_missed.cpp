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
#include <numbers>
#include <vector>

#include "preprocess/components.hpp"
#include "tomodem/spheres.hpp"

namespace tomodem {

BeadList uncovered_glass_candidates(const Volume<uint8_t>& binary, const BeadList& beads, double reference_radius_um,
                                    double min_fraction) {
    BeadList out;
    const Dims d = binary.dims();
    const Spacing s = binary.spacing();
    if (d.count() == 0 || !(reference_radius_um > 0)) return out;
    const double margin = std::max({s.x, s.y, s.z});  // one detection voxel
    std::vector<uint8_t> left(binary.values().begin(), binary.values().end());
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
    std::vector<std::array<double, 3>> sum(c.runs.size(), {0.0, 0.0, 0.0});  // per root run: voxel index sums
    for (std::size_t r = 0; r + 1 < c.row_first.size(); ++r) {
        const double j = double(r % d.ny), k = double(r / d.ny);
        for (std::size_t t = c.row_first[r]; t < c.row_first[r + 1]; ++t) {
            const Run& run = c.runs[t];
            const double len = double(run.b - run.a + 1);
            auto& q = sum[c.root[t]];
            q[0] += 0.5 * (double(run.a) + double(run.b)) * len, q[1] += j * len, q[2] += k * len;
        }
    }
    for (std::size_t t = 0; t < c.runs.size(); ++t) {
        if (c.root[t] != t || double(c.size[t]) < min_voxels) continue;
        const double n = double(c.size[t]);
        Bead b;
        b.centre_um = {(sum[t][0] / n + 0.5) * s.x, (sum[t][1] / n + 0.5) * s.y, (sum[t][2] / n + 0.5) * s.z};
        // The piece's volume-equivalent radius, at most the reference: a
        // small bead's piece started at the reference radius (263 against
        // 211 um) took its coarse fit to 331 um and its full-resolution one
        // off (`medium` at 1/2: 996 -> 997 found). At least 0.6 of it (a
        // piece is at least a fifth of a bead: 0.585).
        const double piece_r = std::cbrt(3.0 * n * s.x * s.y * s.z / (4.0 * std::numbers::pi));
        b.radius_um = std::clamp(piece_r, 0.6 * reference_radius_um, reference_radius_um);
        b.status = BeadStatus::Auto;
        out.push_back(b);
    }
    return out;
}

std::size_t recover_missed(BeadList& beads, RefineReport& refined, const Volume<uint8_t>& binary,
                           double reference_radius_um, double max_overlap, const RefineOptions& options,
                           const std::function<RefineReport(BeadList&, const RefineOptions&)>& refine) {
    if (refined.interior_level.size() != beads.size()) return 0;
    BeadList cand = uncovered_glass_candidates(binary, beads, reference_radius_um);
    if (cand.empty()) return 0;
    const std::size_t n0 = beads.size();
    std::int64_t next_id = 0;
    for (const Bead& b : beads) next_id = std::max(next_id, b.id);
    for (Bead& c : cand) c.id = ++next_id, beads.push_back(c);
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
    auto overlaps = [&](const Bead& c) {
        for (const Bead& k : kept)
            if (overlap_um(c, k) > max_overlap * std::min(c.radius_um, k.radius_um)) return true;
        return false;
    };
    for (std::size_t b = n0; b < beads.size(); ++b) {
        if (!(b < r.interior_level.size() && std::isfinite(r.interior_level[b]))) continue;
        if (overlaps(beads[b])) continue;
        kept.push_back(beads[b]);
        refined.interior_level.push_back(r.interior_level[b]);
        refined.exterior_level.push_back(r.exterior_level[b]);
        refined.blur_um.push_back(r.blur_um[b]);
        refined.fringe_gray.push_back(r.fringe_gray[b]);
    }
    const std::size_t added = kept.size() - n0;
    refined.refined += added;
    beads = std::move(kept);
    return added;
}

}  // namespace tomodem
