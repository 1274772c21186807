// Regions to spheres: statistics, merge, split, flags; see tomodem/spheres.hpp.
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <numeric>
#include <unordered_map>

#include "spheres/list_stats.hpp"
#include "tomodem/eigen.hpp"
#include "tomodem/preprocess.hpp"
#include "tomodem/spheres.hpp"

namespace tomodem {

namespace {

// Additive moments of a voxel set, in micrometres about a fixed origin.
struct Moments {
    double n = 0, sx = 0, sy = 0, sz = 0, sxx = 0, syy = 0, szz = 0, sxy = 0, sxz = 0, syz = 0;
    void add(double x, double y, double z) {
        n += 1, sx += x, sy += y, sz += z;
        sxx += x * x, syy += y * y, szz += z * z, sxy += x * y, sxz += x * z, syz += y * z;
    }
    Moments& operator+=(const Moments& o) {
        n += o.n, sx += o.sx, sy += o.sy, sz += o.sz, sxx += o.sxx, syy += o.syy, szz += o.szz;
        sxy += o.sxy, sxz += o.sxz, syz += o.syz;
        return *this;
    }
    std::array<double, 3> centroid() const { return {sx / n, sy / n, sz / n}; }
    double aspect() const {
        if (n < 2) return 1.0;
        const auto c = centroid();
        Eigen::Matrix3d C;
        C(0, 0) = sxx / n - c[0] * c[0];
        C(1, 1) = syy / n - c[1] * c[1];
        C(2, 2) = szz / n - c[2] * c[2];
        C(0, 1) = C(1, 0) = sxy / n - c[0] * c[1];
        C(0, 2) = C(2, 0) = sxz / n - c[0] * c[2];
        C(1, 2) = C(2, 1) = syz / n - c[1] * c[2];
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C, Eigen::EigenvaluesOnly);
        const auto ev = es.eigenvalues();
        return ev(0) > 1e-12 ? std::sqrt(ev(2) / ev(0)) : 99.0;
    }
};

double r_eq(double volume) { return std::cbrt(3.0 * volume / (4.0 * std::numbers::pi)); }

struct Region {
    Moments m;
    double max_d = 0;
    std::array<double, 3> max_at{};
    std::array<std::size_t, 3> lo{SIZE_MAX, SIZE_MAX, SIZE_MAX}, hi{0, 0, 0};
    bool border = false;
};

std::vector<Region> collect(const LabelVolume& L, const Volume<float>& D, std::uint32_t count) {
    std::vector<Region> r(std::size_t(count) + 1);
    const Dims d = L.dims();
    const Spacing s = L.spacing();
    for (std::size_t k = 0; k < d.nz; ++k)
        for (std::size_t j = 0; j < d.ny; ++j) {
            const std::uint32_t* row = L.data() + L.index(0, j, k);
            const float* drow = D.data() + D.index(0, j, k);
            for (std::size_t i = 0; i < d.nx; ++i) {
                const std::uint32_t l = row[i];
                if (l == 0) continue;
                Region& g = r[l];
                const double x = (i + 0.5) * s.x, y = (j + 0.5) * s.y, z = (k + 0.5) * s.z;
                g.m.add(x, y, z);
                if (drow[i] > g.max_d) g.max_d = drow[i], g.max_at = {x, y, z};
                g.lo = {std::min(g.lo[0], i), std::min(g.lo[1], j), std::min(g.lo[2], k)};
                g.hi = {std::max(g.hi[0], i), std::max(g.hi[1], j), std::max(g.hi[2], k)};
                if (i == 0 || j == 0 || k == 0 || i + 1 == d.nx || j + 1 == d.ny || k + 1 == d.nz) g.border = true;
            }
        }
    return r;
}

RegionStats stats_of(std::uint32_t label, const Region& g, double voxel_volume) {
    RegionStats s;
    s.label = label;
    s.voxels = static_cast<std::uint64_t>(g.m.n);
    s.volume_um3 = g.m.n * voxel_volume;
    s.centroid_um = g.m.centroid();
    s.r_eq_um = r_eq(s.volume_um3);
    s.aspect = g.m.aspect();
    s.max_distance_um = g.max_d;
    s.max_distance_at_um = g.max_at;
    s.lo = g.lo;
    s.hi = g.hi;
    s.touches_border = g.border;
    return s;
}

std::uint32_t max_label(const LabelVolume& L) {
    std::uint32_t m = 0;
    for (std::uint32_t v : L.values()) m = std::max(m, v);
    return m;
}

// Inscribed spheres of one region (crop holds its distance map, 0 outside;
// lo: the crop's corner in the image): centres (um, crop frame) and radii.
// Candidates are voxels of the crop at least min_r deep that are local maxima
// of the whole image's distance map (26-neighbours), taken deepest first
// (raster order on ties); one is kept when it lies outside every kept sphere
// by 0.75 of the two radii together (two touching beads: 2 R apart).
std::vector<std::array<double, 4>> inscribed_spheres(const Volume<float>& crop, const Volume<float>& dist,
                                                     const std::array<std::size_t, 3>& lo, double min_r) {
    const Dims cd = crop.dims(), d = dist.dims();
    const Spacing s = crop.spacing();
    struct Cand { float r; std::size_t i, j, k; };
    std::vector<Cand> cand;
    for (std::size_t k = 0; k < cd.nz; ++k)
        for (std::size_t j = 0; j < cd.ny; ++j)
            for (std::size_t i = 0; i < cd.nx; ++i) {
                const float v = crop(i, j, k);
                if (!(v >= min_r)) continue;
                const std::size_t I = lo[0] + i, J = lo[1] + j, K = lo[2] + k;
                bool peak = true;
                for (int dz = -1; dz <= 1 && peak; ++dz)
                    for (int dy = -1; dy <= 1 && peak; ++dy)
                        for (int dx = -1; dx <= 1 && peak; ++dx) {
                            const std::ptrdiff_t a = std::ptrdiff_t(I) + dx, b = std::ptrdiff_t(J) + dy, c = std::ptrdiff_t(K) + dz;
                            if (a < 0 || b < 0 || c < 0 || a >= std::ptrdiff_t(d.nx) || b >= std::ptrdiff_t(d.ny) || c >= std::ptrdiff_t(d.nz)) continue;
                            if (dist(a, b, c) > v) peak = false;
                        }
                if (peak) cand.push_back({v, i, j, k});
            }
    std::stable_sort(cand.begin(), cand.end(), [](const Cand& x, const Cand& y) { return x.r > y.r; });
    std::vector<std::array<double, 4>> out;
    for (const Cand& c : cand) {
        const double x = (c.i + 0.5) * s.x, y = (c.j + 0.5) * s.y, z = (c.k + 0.5) * s.z;
        bool apart = true;
        for (const auto& o : out) apart = apart && std::hypot(x - o[0], y - o[1], z - o[2]) >= 0.75 * (o[3] + c.r);
        if (apart) out.push_back({x, y, z, double(c.r)});
    }
    return out;
}

}  // namespace

std::vector<RegionStats> region_statistics(const LabelVolume& labels, const Volume<float>& dist) {
    if (!(labels.dims() == dist.dims())) throw InvalidInput("region statistics: labels and distance map differ in size");
    const std::uint32_t n = max_label(labels);
    const auto r = collect(labels, dist, n);
    const Spacing s = labels.spacing();
    std::vector<RegionStats> out;
    for (std::uint32_t l = 1; l <= n; ++l)
        if (r[l].m.n > 0) out.push_back(stats_of(l, r[l], s.x * s.y * s.z));
    return out;
}

std::vector<RegionContact> region_contacts(const LabelVolume& L) {
    std::unordered_map<std::uint64_t, std::uint64_t> faces;
    const Dims d = L.dims();
    auto touch = [&](std::uint32_t a, std::uint32_t b) {
        if (a == 0 || b == 0 || a == b) return;
        if (a > b) std::swap(a, b);
        ++faces[(std::uint64_t(a) << 32) | b];
    };
    for (std::size_t k = 0; k < d.nz; ++k)
        for (std::size_t j = 0; j < d.ny; ++j)
            for (std::size_t i = 0; i < d.nx; ++i) {
                const std::uint32_t a = L(i, j, k);
                if (a == 0) continue;
                if (i + 1 < d.nx) touch(a, L(i + 1, j, k));
                if (j + 1 < d.ny) touch(a, L(i, j + 1, k));
                if (k + 1 < d.nz) touch(a, L(i, j, k + 1));
            }
    std::vector<RegionContact> out;
    out.reserve(faces.size());
    for (const auto& [key, n] : faces) out.push_back({std::uint32_t(key >> 32), std::uint32_t(key & 0xFFFFFFFFu), n});
    std::sort(out.begin(), out.end(), [](const RegionContact& x, const RegionContact& y) {
        return x.a != y.a ? x.a < y.a : x.b < y.b;
    });
    return out;
}

SphereFitResult fit_spheres(LabelVolume& labels, const Volume<float>& dist, const SphereFitOptions& opt,
                            const Progress& progress) {
    if (!(labels.dims() == dist.dims())) throw InvalidInput("fit spheres: labels and distance map differ in size");
    const Dims d = labels.dims();
    const Spacing s = labels.spacing();
    const double vv = s.x * s.y * s.z;
    SphereFitResult res;
    std::uint32_t n = max_label(labels);
    std::vector<Region> reg = collect(labels, dist, n);
    res.report.regions = std::count_if(reg.begin() + 1, reg.end(), [](const Region& g) { return g.m.n > 0; });
    progress.report(0.2);

    // Reference bead volume: median of whole, round regions.
    double vref = opt.reference_volume_um3;
    if (!(vref > 0)) {
        std::vector<double> vols;
        for (std::uint32_t l = 1; l <= n; ++l) {
            const Region& g = reg[l];
            if (g.m.n < 8 || g.border || g.m.aspect() > 1.3) continue;
            if (g.max_d < 0.6 * r_eq(g.m.n * vv)) continue;
            vols.push_back(g.m.n * vv);
        }
        if (vols.empty())
            for (std::uint32_t l = 1; l <= n; ++l)
                if (reg[l].m.n > 0) vols.push_back(reg[l].m.n * vv);
        if (!vols.empty()) {
            std::nth_element(vols.begin(), vols.begin() + vols.size() / 2, vols.end());
            vref = vols[vols.size() / 2];
        } else {
            vref = 1.0;
        }
    }
    res.report.reference_volume_um3 = vref;
    res.report.reference_radius_um = r_eq(vref);

    // Merge over-segmentation, greedily by overlap, until nothing changes.
    std::vector<std::uint32_t> parent(std::size_t(n) + 1);
    std::iota(parent.begin(), parent.end(), 0u);
    auto find = [&](std::uint32_t a) {
        while (parent[a] != a) a = parent[a] = parent[parent[a]];
        return a;
    };
    std::vector<Moments> gm(std::size_t(n) + 1);
    std::vector<int> parts(std::size_t(n) + 1, 1);
    std::vector<double> gmax(std::size_t(n) + 1, 0.0);
    for (std::uint32_t l = 1; l <= n; ++l) gm[l] = reg[l].m, gmax[l] = reg[l].max_d;
    const auto contacts = region_contacts(labels);
    for (int round = 0; round < 8; ++round) {
        struct Cand { double overlap; std::uint32_t a, b; };
        std::map<std::pair<std::uint32_t, std::uint32_t>, bool> seen;
        std::vector<Cand> cands;
        for (const auto& c : contacts) {
            std::uint32_t a = find(c.a), b = find(c.b);
            if (a == b) continue;
            if (a > b) std::swap(a, b);
            if (!seen.emplace(std::make_pair(a, b), true).second) continue;
            const double ra = r_eq(gm[a].n * vv), rb = r_eq(gm[b].n * vv);
            const auto ca = gm[a].centroid(), cb = gm[b].centroid();
            const double dd = std::hypot(ca[0] - cb[0], ca[1] - cb[1], ca[2] - cb[2]);
            const double ov = (ra + rb - dd) / std::min(ra, rb);
            if (ov < opt.merge_overlap) continue;
            Moments u = gm[a];
            u += gm[b];
            // The union must be round, and either of a bead's volume or filled
            // by its inscribed sphere (when the fragments set the median).
            const bool filled = std::max(gmax[a], gmax[b]) > 0.8 * r_eq(u.n * vv);
            if (u.aspect() > opt.merge_max_aspect || (u.n * vv > opt.under_volume_ratio * vref && !filled)) continue;
            cands.push_back({ov, a, b});
        }
        if (cands.empty()) break;
        std::sort(cands.begin(), cands.end(), [](const Cand& x, const Cand& y) {
            return x.overlap != y.overlap ? x.overlap > y.overlap : (x.a != y.a ? x.a < y.a : x.b < y.b);
        });
        std::vector<uint8_t> touched(std::size_t(n) + 1, 0);
        for (const Cand& c : cands) {
            if (touched[c.a] || touched[c.b]) continue;  // re-evaluate next round with updated moments
            touched[c.a] = touched[c.b] = 1;
            parent[c.b] = c.a;
            gm[c.a] += gm[c.b];
            gmax[c.a] = std::max(gmax[c.a], gmax[c.b]);
            parts[c.a] += parts[c.b];
        }
    }
    progress.report(0.4);

    // Relabel by group root.
    for (auto& v : labels.values())
        if (v) v = find(v);

    // Classify groups; try to split the suspicious ones.
    struct Out { std::uint32_t label; BeadStatus status; std::string reason; };
    std::vector<Out> outs;
    std::uint32_t next_label = n;
    std::vector<Region> final_reg(std::size_t(n) + 1);
    // Group membership lists.
    std::vector<std::vector<std::uint32_t>> members(std::size_t(n) + 1);
    for (std::uint32_t q = 1; q <= n; ++q)
        if (reg[q].m.n > 0) members[find(q)].push_back(q);
    std::vector<std::uint64_t> contact_faces(std::size_t(n) + 1, 0);
    for (const auto& c : contacts) {
        const std::uint32_t a = find(c.a), b = find(c.b);
        if (a != b) contact_faces[a] += c.faces, contact_faces[b] += c.faces;
    }
    std::vector<Region> extra;  // regions created by splits, label next_label+1..
    for (std::uint32_t l = 1; l <= n; ++l) {
        if (members[l].empty() || find(l) != l) continue;
        Region g;
        g.m = gm[l];
        for (std::uint32_t q : members[l]) {
            if (reg[q].max_d > g.max_d) g.max_d = reg[q].max_d, g.max_at = reg[q].max_at;
            for (int a = 0; a < 3; ++a) g.lo[a] = std::min(g.lo[a], reg[q].lo[a]), g.hi[a] = std::max(g.hi[a], reg[q].hi[a]);
            g.border = g.border || reg[q].border;
        }
        final_reg[l] = g;
        const double vol = g.m.n * vv, asp = g.m.aspect();
        const bool merged = members[l].size() > 1;
        if (!g.border && vol < opt.drop_volume_ratio * vref && contact_faces[l] == 0) {
            ++res.report.dropped;
            outs.push_back({l, BeadStatus::Auto, "drop"});
            continue;
        }
        // Several beads in one region: too big and not a sphere (one large
        // bead is round and its inscribed sphere nearly fills it), or far too
        // elongated for one bead.
        const bool round = asp < 1.25 && g.max_d > 0.8 * r_eq(vol);
        const bool too_big = vol > opt.under_volume_ratio * vref && !round;
        const bool too_long = asp > opt.max_aspect;
        if ((too_big || too_long) && opt.split) {
            // Re-flood this region alone with a smaller h.
            const auto& lo = g.lo;
            const auto& hi = g.hi;
            const Dims cd{hi[0] - lo[0] + 1, hi[1] - lo[1] + 1, hi[2] - lo[2] + 1};
            Volume<float> crop(cd, s, 0.0f);
            for (std::size_t k = 0; k < cd.nz; ++k)
                for (std::size_t j = 0; j < cd.ny; ++j)
                    for (std::size_t i = 0; i < cd.nx; ++i)
                        if (labels(lo[0] + i, lo[1] + j, lo[2] + k) == l)
                            crop(i, j, k) = dist(lo[0] + i, lo[1] + j, lo[2] + k);
            // Accept a split of the region into parts 1..np of pl (crop
            // coordinates; 0: voxels that leave the region): part 1 keeps
            // label l, the others get new labels.
            auto accept = [&](const LabelVolume& pl, std::uint32_t np, std::vector<Region> part_regions) {
            // Accept: part 1 keeps label l, the others get new labels.
            std::vector<std::uint32_t> lab(np + 1, 0);
            lab[1] = l;
            for (std::uint32_t p = 2; p <= np; ++p) lab[p] = ++next_label;
            for (std::size_t k = 0; k < cd.nz; ++k)
                for (std::size_t j = 0; j < cd.ny; ++j)
                    for (std::size_t i = 0; i < cd.nx; ++i) {
                        const std::uint32_t p = pl(i, j, k);
                        std::uint32_t& v = labels(lo[0] + i, lo[1] + j, lo[2] + k);
                        if (v == l) v = lab[p];  // unassigned voxels (p = 0) leave the region
                    }
            for (std::uint32_t p = 1; p <= np; ++p) {
                Region pr = part_regions[p];
                // Part moments are in crop coordinates: shift to the image.
                Moments m;
                const double ox = lo[0] * s.x, oy = lo[1] * s.y, oz = lo[2] * s.z;
                const Moments& q = pr.m;
                m.n = q.n;
                m.sx = q.sx + ox * q.n, m.sy = q.sy + oy * q.n, m.sz = q.sz + oz * q.n;
                m.sxx = q.sxx + 2 * ox * q.sx + ox * ox * q.n;
                m.syy = q.syy + 2 * oy * q.sy + oy * oy * q.n;
                m.szz = q.szz + 2 * oz * q.sz + oz * oz * q.n;
                m.sxy = q.sxy + ox * q.sy + oy * q.sx + ox * oy * q.n;
                m.sxz = q.sxz + ox * q.sz + oz * q.sx + ox * oz * q.n;
                m.syz = q.syz + oy * q.sz + oz * q.sy + oy * oz * q.n;
                pr.m = m;
                pr.max_at = {pr.max_at[0] + ox, pr.max_at[1] + oy, pr.max_at[2] + oz};
                for (int a = 0; a < 3; ++a) pr.lo[a] += lo[a], pr.hi[a] += lo[a];
                // Parts cut by the image border stay flagged.
                const bool pb = pr.lo[0] == 0 || pr.lo[1] == 0 || pr.lo[2] == 0 || pr.hi[0] + 1 == d.nx ||
                                pr.hi[1] + 1 == d.ny || pr.hi[2] + 1 == d.nz;
                pr.border = pb;
                const Out out{p == 1 ? l : lab[p], pb ? BeadStatus::Flagged : BeadStatus::Split, pb ? "border" : ""};
                if (p == 1) final_reg[l] = pr;
                else extra.push_back(pr);
                outs.push_back(out);
            }
            };
            // A split is kept when every part is a plausible bead.
            auto plausible = [&](const std::vector<Region>& part_regions, std::uint32_t np) {
                for (std::uint32_t p = 1; p <= np; ++p) {
                    const double pv = part_regions[p].m.n * vv;
                    const bool cut = g.border;  // parts of a border region may be partial beads
                    if ((!cut && pv < 0.3 * vref) || pv < 0.1 * vref || (!cut && part_regions[p].m.aspect() > opt.max_aspect) ||
                        pv > opt.under_volume_ratio * vref * 1.3)
                        return false;
                }
                return true;
            };
            bool done = false;
            for (double f : {0.5, 0.25, 0.125}) {
                WatershedOptions wo;
                wo.h_um = opt.h_um * f;
                const auto ws = watershed(crop, wo);
                if (ws.count < 2) continue;
                const auto part_regions = collect(ws.labels, crop, ws.count);
                if (!plausible(part_regions, ws.count)) continue;
                accept(ws.labels, ws.count, part_regions);
                ++res.report.split;
                done = true;
                break;
            }
            if (!done) {
                // Beads pressed together (or against the wall) with a neck too
                // shallow for any h: their inscribed spheres. Greedily, the
                // largest local maximum of the distance map (over the whole
                // image, so a piece of a neighbour cut into this region, whose
                // distance rises into the neighbour, gives none) that lies
                // outside the spheres taken so far; voxels then go to the
                // sphere of the least power distance |x - c| - r, within
                // 0.35 r + 1 voxel of its surface (farther ones, a piece of a
                // neighbour, leave the region).
                const auto pieces = inscribed_spheres(crop, dist, lo, 0.6 * r_eq(vref));
                if (pieces.size() >= 1) {
                    LabelVolume pl(cd, s, 0u);
                    const double vx = std::min({s.x, s.y, s.z});
                    for (std::size_t k = 0; k < cd.nz; ++k)
                        for (std::size_t j = 0; j < cd.ny; ++j)
                            for (std::size_t i = 0; i < cd.nx; ++i) {
                                if (!(crop(i, j, k) > 0)) continue;
                                const double x = (i + 0.5) * s.x, y = (j + 0.5) * s.y, z = (k + 0.5) * s.z;
                                double best = 1e300;
                                std::uint32_t bp = 0;
                                for (std::size_t q = 0; q < pieces.size(); ++q) {
                                    const auto& c = pieces[q];
                                    const double pd = std::hypot(x - c[0], y - c[1], z - c[2]) - c[3];
                                    if (pd < best) best = pd, bp = static_cast<std::uint32_t>(q + 1);
                                }
                                if (best <= 0.35 * pieces[bp - 1][3] + vx) pl(i, j, k) = bp;
                            }
                    const auto np = static_cast<std::uint32_t>(pieces.size());
                    const auto part_regions = collect(pl, crop, np);
                    bool nonempty = true;
                    for (std::uint32_t p = 1; p <= np; ++p) nonempty = nonempty && part_regions[p].m.n > 0;
                    // ... and the parts hold on average at least 0.7 of a
                    // bead (a rod or a slab has inscribed spheres all along).
                    double assigned = 0;
                    for (std::uint32_t p = 1; p <= np; ++p) assigned += part_regions[p].m.n * vv;
                    if (nonempty && assigned >= 0.7 * vref * np && plausible(part_regions, np) &&
                        (np >= 2 || part_regions[1].m.n * vv <= opt.under_volume_ratio * vref)) {
                        accept(pl, np, part_regions);
                        if (np >= 2) ++res.report.split;
                        else ++res.report.trimmed;
                        done = true;
                    }
                }
            }
            if (done) continue;
        }
        if (g.border) {
            outs.push_back({l, BeadStatus::Flagged, "border"});
        } else if (too_big) {
            outs.push_back({l, BeadStatus::Flagged, "under_segmented"});
        } else if (vol < opt.small_volume_ratio * vref || (too_long && vol < 0.7 * vref)) {
            outs.push_back({l, BeadStatus::Flagged, contact_faces[l] > 0 ? "bad_cut" : "small"});
        } else if (too_long) {
            outs.push_back({l, BeadStatus::Flagged, "aspherical"});
        } else {
            outs.push_back({l, merged ? BeadStatus::Merged : BeadStatus::Auto, ""});
            if (merged) ++res.report.merged;
        }
    }
    progress.report(0.8);

    // Final numbering: beads in raster order of their region's first voxel.
    final_reg.resize(std::size_t(next_label) + 1);
    for (std::size_t e = 0; e < extra.size(); ++e) final_reg[n + 1 + e] = extra[e];
    std::vector<const Out*> by_label(std::size_t(next_label) + 1, nullptr);
    for (const Out& o : outs) by_label[o.label] = &o;
    std::vector<std::uint32_t> new_id(std::size_t(next_label) + 1, 0);
    std::uint32_t id = 0;
    for (auto& v : labels.values()) {
        if (!v) continue;
        const Out* o = by_label[v];
        if (!o || o->reason == "drop") {
            v = 0;
            continue;
        }
        if (!new_id[v]) new_id[v] = ++id;
        v = new_id[v];
    }
    res.beads.resize(id);
    res.regions.resize(id);
    for (std::uint32_t l = 1; l <= next_label; ++l) {
        if (!new_id[l]) continue;
        const Out& o = *by_label[l];
        const RegionStats st = stats_of(new_id[l], final_reg[l], vv);
        Bead& b = res.beads[new_id[l] - 1];
        b.id = new_id[l];
        b.centre_um = st.centroid_um;
        b.radius_um = st.r_eq_um;
        b.status = o.status;
        b.flag_reason = o.reason;
        b.quality = st.r_eq_um > 0 ? std::min(1.0, st.max_distance_um / st.r_eq_um) : 0.0;
        res.regions[new_id[l] - 1] = st;
        if (o.status == BeadStatus::Flagged) {
            ++res.report.flagged;
            if (o.reason == "border") ++res.report.border;
            else if (o.reason == "under_segmented") ++res.report.under_segmented;
            else if (o.reason == "bad_cut") ++res.report.bad_cut;
            else if (o.reason == "aspherical") ++res.report.aspherical;
        }
    }
    res.report.beads = res.beads.size();
    progress.report(1.0);
    return res;
}

std::size_t drop_overlapping_beads(BeadList& beads, double max_overlap, RefineReport* refined) {
    std::vector<std::size_t> order(beads.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
        return beads[a].centre_um[2] != beads[b].centre_um[2] ? beads[a].centre_um[2] < beads[b].centre_um[2] : a < b;
    });
    double rmax = 0;
    for (const Bead& b : beads) rmax = std::max(rmax, b.radius_um);
    // Pairs first, then drops (the smaller of each pair; ties: the later one),
    // so the result does not depend on the scan order.
    std::vector<uint8_t> drop(beads.size(), 0);
    for (std::size_t x = 0; x < order.size(); ++x) {
        const Bead& A = beads[order[x]];
        for (std::size_t y = x + 1; y < order.size(); ++y) {
            const Bead& B = beads[order[y]];
            if (B.centre_um[2] - A.centre_um[2] > A.radius_um + rmax) break;
            const std::size_t a = order[x], b = order[y];
            // The flagged one of the pair goes (a bad cut, a fragment, a fit
            // that failed), else the smaller; a flagged fit at half the
            // overlap two unflagged ones need (beads pressed over a wide
            // contact overlap by up to ~0.4 of the radius at the detection scale).
            const bool fa = A.status == BeadStatus::Flagged, fb = B.status == BeadStatus::Flagged;
            const bool drop_a = fa != fb ? fa : (A.radius_um < B.radius_um || (A.radius_um == B.radius_um && a > b));
            const double limit = (drop_a ? fa : fb) ? max_overlap : 2 * max_overlap;
            if (overlap_um(A, B) <= limit * std::min(A.radius_um, B.radius_um)) continue;
            drop[drop_a ? a : b] = 1;
        }
    }
    BeadList kept;
    kept.reserve(beads.size());
    for (std::size_t b = 0; b < beads.size(); ++b)
        if (!drop[b]) kept.push_back(beads[b]);
    const std::size_t n = beads.size() - kept.size();
    if (refined && refined->interior_level.size() == beads.size()) erase_levels(*refined, drop);
    beads = std::move(kept);
    return n;
}

std::size_t drop_splashes(BeadList& beads, const RefineReport& refined, double glass_level, double void_level,
                          const std::vector<SplashBlob>* splashes) {
    const std::size_t n = beads.size();
    const double contrast = glass_level - void_level;
    if (n < 10 || refined.interior_level.size() != n || !(contrast > 0)) return 0;
    // A glass/air edge has the phase-contrast fringe (refine.cpp's f): the
    // beads' median is 61-66 gray on the phantoms, spread 2-3 at 27.5 um
    // voxels, 35-48 at 50 um (spread 9-13). A splash lying in the air between
    // beads, refined as a ball, has none (23 of the 24 false fits of seeds
    // 1-4 at 1/1 and 1/2 read -43 to 0.2 gray) and sits on its splash's blob:
    // within half its radius of the blob's centre, or within the blob's
    // reach (2 sigma; `medium` seed 3's splash at the wall, fitted 0.87 of
    // its radius and 1.7 sigma off). The poorly fitted beads with as little
    // fringe lay 1.8 radii and more from the nearest blob, and the paper's
    // size's aspherical bead 885 (fringe 7 of 69) 0.95 radii and 7 sigma
    // from one. Off where the fringe is not fitted (all zero).
    auto count_finite = [](const std::vector<double>& v) {
        return std::count_if(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
    };
    double fringe_floor = -std::numeric_limits<double>::infinity();
    if (refined.fringe_gray.size() == n && count_finite(refined.fringe_gray) >= 10) {
        const double m = median_of_finite(refined.fringe_gray);
        if (m > 0) fringe_floor = 0.25 * m;
    }
    // A glass/air edge is as sharp as the scanner's blur: the beads' fitted
    // blur stays within 0.92-1.18 of their median (p0.1-p99.9 on 15 runs,
    // at most 2.15 for a bead fitted a third small); a splash fitted as a
    // ball with some fringe read 5.3 (ring-20 `medium` at 1/1).
    std::vector<double> blur;
    if (refined.blur_um.size() == n)
        for (double v : refined.blur_um)
            if (std::isfinite(v) && v > 0) blur.push_back(v);
    double blur_ceiling = std::numeric_limits<double>::infinity();
    if (blur.size() >= 10) blur_ceiling = 3.0 * median_of_finite(std::move(blur));
    // No glass/air edge: the refinement found none, one without the fringe,
    // or one far more blurred than the beads'.
    auto edgeless = [&](std::size_t b) {
        return !std::isfinite(refined.interior_level[b]) ||
               (refined.fringe_gray.size() == n && refined.fringe_gray[b] < fringe_floor) ||
               (refined.blur_um.size() == n && refined.blur_um[b] > blur_ceiling);
    };
    auto on_a_splash = [&](std::size_t b) {
        if (!splashes || !edgeless(b)) return false;
        for (const SplashBlob& s : *splashes) {
            const double dx = s.centre_um[0] - beads[b].centre_um[0], dy = s.centre_um[1] - beads[b].centre_um[1],
                         dz = s.centre_um[2] - beads[b].centre_um[2];
            const double reach = std::max(0.5 * beads[b].radius_um, 2.0 * s.sigma_um);
            if (dx * dx + dy * dy + dz * dz < reach * reach) return true;
        }
        return false;
    };
    const RadiusSpread radii = radius_spread(beads);
    const double small = radii.median - 4.0 * radii.sigma;
    BeadList kept;
    kept.reserve(n);
    for (std::size_t b = 0; b < n; ++b) {
        const double in = refined.interior_level[b];
        // A small fit without the fringe is no bead either, whatever its
        // level: a faint splash fitted beside its blob (`medium` seed 2,
        // 137 um at 172 um from the blob, 168 gray for glass at 163).
        const bool glass_edge = std::isfinite(in) && in - glass_level <= 0.4 * contrast && !edgeless(b);
        if (beads[b].radius_um < small && !glass_edge) continue;
        // Whatever its size, an inside brighter than glass by more than the
        // glass/void contrast is no glass bead: a piece of the bottom plate
        // (190 gray) left inside, a splash refined as a ball (measured
        // 1.07-7.4 contrasts on 21 scans, none a bead; beads under a splash
        // read 0.42-0.65, with the splash fitted beside them 0.5).
        if (std::isfinite(in) && in - glass_level > contrast) continue;
        if (on_a_splash(b)) continue;
        kept.push_back(beads[b]);
    }
    const std::size_t dropped = n - kept.size();
    beads = std::move(kept);
    return dropped;
}

}  // namespace tomodem
