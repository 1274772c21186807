// Pouring a dense random packing into the hourglass container.
//
// Sequential drop-and-roll deposition (Visscher & Bolsterli, Nature 239, 504
// (1972)): each bead falls straight down from a random point above the heap
// onto the first bead below it, then rolls downhill until it rests on three
// supports. Rolling is a projected descent: a small step along -z, then the
// sphere is projected out of every neighbour and wall it overlaps (a few
// Gauss-Seidel sweeps); a step that gains no height or cannot be made feasible
// halves the step, and the bead stops when the step is below 1e-4 radii.
// Deposition alone gives a loose packing (0.57 in our container, the
// sequential model's ~0.58 less the wall); a collective relaxation, overdamped
// frictionless motion under gravity with a decaying shake (the geometric
// analogue of a poured, slightly vibrated packing), compacts it into the
// paper's range (0.58-0.64), and a final bead-by-bead projection removes the
// overlaps down to overlap_tol_um.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <unordered_map>
#include <vector>

#include "phantom/geometry.hpp"
#include "phantom/random.hpp"
#include "tomodem/error.hpp"
#include "tomodem/phantom.hpp"

namespace tomodem {
namespace {

using namespace phantom_detail;

// Uniform cell grid of bead indices keyed by cell coordinates.
class CellGrid {
public:
    explicit CellGrid(double cell) : cell_(cell) {}
    void insert(int id, const Vec3& p) { cells_[key(p)].push_back(id); }
    void remove(int id, const Vec3& p) {
        auto& v = cells_[key(p)];
        v.erase(std::find(v.begin(), v.end(), id));
    }
    void move(int id, const Vec3& from, const Vec3& to) {
        if (key(from) == key(to)) return;
        remove(id, from);
        insert(id, to);
    }
    // Every bead in the 27 cells around p, ascending.
    void around(const Vec3& p, std::vector<int>& out) const {
        out.clear();
        const long cx = coord(p[0]), cy = coord(p[1]), cz = coord(p[2]);
        for (long dz = -1; dz <= 1; ++dz)
            for (long dy = -1; dy <= 1; ++dy)
                for (long dx = -1; dx <= 1; ++dx) {
                    const auto it = cells_.find(pack(cx + dx, cy + dy, cz + dz));
                    if (it != cells_.end()) out.insert(out.end(), it->second.begin(), it->second.end());
                }
        std::sort(out.begin(), out.end());
    }

private:
    long coord(double v) const { return static_cast<long>(std::floor(v / cell_)); }
    static long long pack(long x, long y, long z) {
        return ((static_cast<long long>(x) + (1 << 20)) << 42) | ((static_cast<long long>(y) + (1 << 20)) << 21) |
               (static_cast<long long>(z) + (1 << 20));
    }
    long long key(const Vec3& p) const { return pack(coord(p[0]), coord(p[1]), coord(p[2])); }
    double cell_;
    std::unordered_map<long long, std::vector<int>> cells_;
};

class Pourer {
public:
    Pourer(const Container& c, std::vector<PhantomBead>& beads, double tol)
        : geo_(c), beads_(beads), tol_(tol), grid_(cell_size(beads)) {}

    static double cell_size(const std::vector<PhantomBead>& b) {
        double rmax = 0;
        for (const auto& x : b) rmax = std::max(rmax, x.collision_radius_um);
        return 2.5 * rmax;
    }

    const ContainerGeometry& geometry() const { return geo_; }

    // Projects sphere i (radius r) at p out of placed neighbours and walls;
    // returns the largest remaining overlap.
    double project(int i, Vec3& p) {
        const double r = beads_[i].collision_radius_um;
        grid_.around(p, near_);
        double viol = 0;
        for (int sweep = 0; sweep < 40; ++sweep) {
            viol = 0;
            Vec3 push;
            const double cw = geo_.clearance(p, r, &push);
            if (cw < 0) {
                p = add(p, scale(push, 1.0 + 1e-9));
                viol = std::max(viol, -cw);
            }
            for (int j : near_) {
                if (j == i || !placed_[j]) continue;
                const Vec3 d = sub(p, centre(j));
                const double dist = norm(d);
                const double ov = r + beads_[j].collision_radius_um - dist;
                if (ov > 0) {
                    const Vec3 dir = dist > 0 ? scale(d, 1.0 / dist) : Vec3{0, 0, 1};
                    p = add(p, scale(dir, ov * (1.0 + 1e-9)));
                    viol = std::max(viol, ov);
                }
            }
            if (viol < 1e-3 * tol_) break;
        }
        return overlap(i, p);
    }

    // Largest overlap of sphere i at p with placed neighbours and walls.
    double overlap(int i, const Vec3& p) {
        const double r = beads_[i].collision_radius_um;
        double worst = std::max(0.0, -geo_.clearance(p, r));
        grid_.around(p, near_);
        for (int j : near_) {
            if (j == i || !placed_[j]) continue;
            worst = std::max(worst, r + beads_[j].collision_radius_um - norm(sub(p, centre(j))));
        }
        return worst;
    }

    // Rolls bead i downhill from p (feasible) to rest; returns the rest position.
    Vec3 roll(int i, Vec3 p) {
        const double r = beads_[i].collision_radius_um;
        const double smax = 0.2 * r;
        double s = smax;
        for (int iter = 0; iter < 20000 && s > 1e-4 * r; ++iter) {
            Vec3 t = {p[0], p[1], p[2] - s};
            if (project(i, t) <= tol_ && t[2] < p[2] - 1e-7 * r) {
                // Projection may not move a bead sideways farther than the step
                // (no tunnelling through a gap between neighbours).
                if (norm(sub(t, p)) <= 2.0 * s) {
                    p = t;
                    s = std::min(smax, s * 1.5);
                    continue;
                }
            }
            s *= 0.5;
        }
        return p;
    }

    void place(int i, const Vec3& p) {
        beads_[i].bead.centre_um = p;
        placed_[i] = true;
        grid_.insert(i, p);
    }
    void relocate(int i, const Vec3& p) {
        grid_.move(i, beads_[i].bead.centre_um, p);
        beads_[i].bead.centre_um = p;
    }
    const Vec3& centre(int j) const { return beads_[j].bead.centre_um; }
    void around(const Vec3& p, std::vector<int>& out) const { grid_.around(p, out); }
    void init(std::size_t n) { placed_.assign(n, false); }
    bool placed(int j) const { return placed_[j]; }

private:
    ContainerGeometry geo_;
    std::vector<PhantomBead>& beads_;
    double tol_;
    CellGrid grid_;
    std::vector<char> placed_;
    std::vector<int> near_;
};

// A proper rotation from three uniforms (Shoemake's uniform quaternion).
std::array<double, 9> random_rotation(Rng& rng) {
    const double u1 = rng.uniform(), u2 = rng.uniform(), u3 = rng.uniform();
    const double a = std::sqrt(1 - u1), b = std::sqrt(u1);
    const double w = a * std::sin(2 * std::numbers::pi * u2), x = a * std::cos(2 * std::numbers::pi * u2);
    const double y = b * std::sin(2 * std::numbers::pi * u3), z = b * std::cos(2 * std::numbers::pi * u3);
    return {1 - 2 * (y * y + z * z), 2 * (x * y - z * w),     2 * (x * z + y * w),
            2 * (x * y + z * w),     1 - 2 * (x * x + z * z), 2 * (y * z - x * w),
            2 * (x * z - y * w),     2 * (y * z + x * w),     1 - 2 * (x * x + y * y)};
}

double draw_radius(Rng& rng, const RadiusDistribution& d) {
    for (int attempt = 0; attempt < 10000; ++attempt) {
        const double r = d.mean_um + d.sd_um * rng.normal();
        if (r >= d.min_um && r <= d.max_um) return r;
    }
    throw InvalidInput("radius distribution: mean_um " + std::to_string(d.mean_um) +
                       " lies too far outside [min_um, max_um]");
}

}  // namespace

std::vector<PhantomBead> pour_packing(const Container& c, const PackingParams& p, std::uint64_t seed,
                                      const Progress& progress) {
    if (p.n_beads < 1) throw InvalidInput("n_beads: " + std::to_string(p.n_beads) + " must be at least 1");
    Rng rng(hash2(seed, 0x7061636b));  // "pack"
    const std::size_t n = static_cast<std::size_t>(p.n_beads);

    // Sizes, shapes and bubbles first, so they do not depend on the settling.
    std::vector<PhantomBead> beads(n);
    for (std::size_t i = 0; i < n; ++i) {
        auto& b = beads[i];
        b.bead.id = static_cast<std::int64_t>(i + 1);
        b.bead.radius_um = draw_radius(rng, p.radius);
        b.bead.shape = "sphere";
        b.collision_radius_um = b.bead.radius_um;
        b.semi_axes_um = {b.bead.radius_um, b.bead.radius_um, b.bead.radius_um};
    }
    const int n_asph = std::min<int>(p.aspherical_count, static_cast<int>(n));
    for (int k = 0; k < n_asph; ++k) {
        // Every k-th bead in a random rotation of the ids, so they spread over the heap.
        std::size_t i;
        do {
            i = static_cast<std::size_t>(rng.below(static_cast<int>(n)));
        } while (beads[i].bead.shape != "sphere");
        auto& b = beads[i];
        const double q = rng.uniform(p.aspect_min, p.aspect_max);
        const double r = b.bead.radius_um;  // volume-equivalent: a * b * c = r^3
        b.semi_axes_um = {r * std::cbrt(q * q), r / std::cbrt(q), r / std::cbrt(q)};
        b.rotation = random_rotation(rng);
        b.collision_radius_um = b.semi_axes_um[0];
        b.bead.shape = "ellipsoid";
    }
    for (auto& b : beads) {
        const double draw = rng.uniform();
        const double rel = rng.uniform(p.bubble_radius_min_rel, p.bubble_radius_max_rel);
        const Vec3 dir = {rng.normal(), rng.normal(), rng.normal()};
        const double frac = std::cbrt(rng.uniform());
        if (b.bead.shape != "sphere" || draw >= p.bubble_fraction) continue;
        const double r = b.bead.radius_um;
        b.bubble_radius_um = rel * r;
        // Off-centre, at least 10% of the radius inside the glass surface.
        const double max_off = std::max(0.0, 0.9 * r - b.bubble_radius_um);
        const double len = norm(dir);
        b.bubble_centre_um = len > 0 ? scale(dir, frac * max_off / len) : Vec3{0, 0, 0};  // relative for now
    }

    Pourer pour(c, beads, p.overlap_tol_um);
    pour.init(n);
    const auto& geo = pour.geometry();
    const double tilt_allow = geo.radius * std::abs(std::sin(std::acos(std::clamp(geo.normal[2], -1.0, 1.0))));

    double top = geo.hole[2];
    for (std::size_t i = 0; i < n; ++i) {
        const double r = beads[i].collision_radius_um;
        Vec3 start;
        for (int attempt = 0;; ++attempt) {
            // A random point of the cylinder's cross-section at the heap top.
            const double rho = (geo.radius - r) * std::sqrt(rng.uniform()) * 0.999;
            const double phi = 2 * std::numbers::pi * rng.uniform();
            Vec3 e1, e2;
            frame_of(geo.axis, e1, e2);
            const double zt = top + r;
            const Vec3 on_axis = add(geo.axis_point, scale(geo.axis, (zt - geo.axis_point[2]) / geo.axis[2]));
            start = add(on_axis, add(scale(e1, rho * std::cos(phi)), scale(e2, rho * std::sin(phi))));
            // Fall straight down onto the highest bead below (or the plate).
            double z = geo.hole[2] + tilt_allow + r + 1.0;
            for (std::size_t j = 0; j < i; ++j) {
                const double rr = r + beads[j].collision_radius_um;
                const double dx = start[0] - beads[j].bead.centre_um[0], dy = start[1] - beads[j].bead.centre_um[1];
                const double h2 = rr * rr - dx * dx - dy * dy;
                if (h2 > 0) z = std::max(z, beads[j].bead.centre_um[2] + std::sqrt(h2) + 1e-6 * r);
            }
            start[2] = z;
            if (pour.project(static_cast<int>(i), start) <= p.overlap_tol_um) break;
            if (attempt > 1000) throw NotConverged("phantom packing: no room to drop bead " + std::to_string(i + 1));
        }
        const Vec3 rest = pour.roll(static_cast<int>(i), start);
        pour.place(static_cast<int>(i), rest);
        top = std::max(top, rest[2] + r);
        if (i % 64 == 0) progress.report(0.5 * static_cast<double>(i) / static_cast<double>(n));
    }

    // Collective relaxation: overdamped frictionless motion under gravity
    // (every bead steps down by g, overlaps are pushed apart half each way,
    // walls push fully), with a small decaying shake; gravity and shake fade
    // out over the first 70 % of the iterations, then overlaps are removed.
    const int iters = std::max(0, p.relax_iterations);
    if (iters > 0) {
        const double rmean = p.radius.mean_um;
        const double skin = 0.2 * rmean;
        std::vector<Vec3> disp(n), at_build(n);
        std::vector<std::vector<int>> nbr(n);
        std::vector<int> cand;
        auto rebuild = [&] {
            for (std::size_t i = 0; i < n; ++i) {
                pour.around(beads[i].bead.centre_um, cand);
                nbr[i].clear();
                for (int j : cand) {
                    if (j == static_cast<int>(i)) continue;
                    const double reach = beads[i].collision_radius_um + beads[j].collision_radius_um + skin;
                    const Vec3 d = sub(beads[i].bead.centre_um, beads[j].bead.centre_um);
                    if (dot(d, d) < reach * reach) nbr[i].push_back(j);
                }
                at_build[i] = beads[i].bead.centre_um;
            }
        };
        rebuild();
        for (int it = 0; it < iters; ++it) {
            const double fade = std::max(0.0, 1.0 - it / (0.7 * iters));
            const double g = p.relax_gravity_rel * rmean * fade;
            const double shake = p.relax_shake_rel * rmean * fade * fade;
            for (std::size_t i = 0; i < n; ++i) {
                const auto& bi = beads[i];
                Vec3 d = {0, 0, -g};
                if (shake > 0) {
                    Rng local(hash2(seed ^ 0x736861ULL, static_cast<std::uint64_t>(it) * n + i));
                    d = add(d, {shake * (2 * local.uniform() - 1), shake * (2 * local.uniform() - 1),
                                shake * (2 * local.uniform() - 1)});
                }
                for (int j : nbr[i]) {
                    const Vec3 r = sub(bi.bead.centre_um, beads[j].bead.centre_um);
                    const double dist = norm(r);
                    const double ov = bi.collision_radius_um + beads[j].collision_radius_um - dist;
                    if (ov > 0 && dist > 0) d = add(d, scale(r, 0.5 * ov / dist));
                }
                Vec3 push;
                if (geo.clearance(bi.bead.centre_um, bi.collision_radius_um, &push) < 0) d = add(d, push);
                disp[i] = d;
            }
            double moved = 0;
            for (std::size_t i = 0; i < n; ++i) {
                pour.relocate(static_cast<int>(i), add(beads[i].bead.centre_um, disp[i]));
                moved = std::max(moved, norm(sub(beads[i].bead.centre_um, at_build[i])));
            }
            if (moved > 0.45 * skin) rebuild();
            if (it % 32 == 0) progress.report(0.5 + 0.45 * it / iters);
        }
        // Remove what overlap is left: Gauss-Seidel over pairs, each pair's
        // overlap split between its beads (a wall takes none), bottom up,
        // until a full check finds nothing above overlap_tol_um.
        std::vector<int> order(n);
        for (std::size_t i = 0; i < n; ++i) order[i] = static_cast<int>(i);
        std::stable_sort(order.begin(), order.end(),
                         [&](int a, int b) { return beads[a].bead.centre_um[2] < beads[b].bead.centre_um[2]; });
        for (int sweep = 0;; ++sweep) {
            double moved = 0;
            for (int i : order) {
                auto& bi = beads[i];
                Vec3 push;
                if (geo.clearance(bi.bead.centre_um, bi.collision_radius_um, &push) < 0) {
                    pour.relocate(i, add(bi.bead.centre_um, scale(push, 1.0 + 1e-6)));
                }
                for (int j : nbr[i]) {
                    const Vec3 r = sub(bi.bead.centre_um, beads[j].bead.centre_um);
                    const double dist = norm(r);
                    const double ov = bi.collision_radius_um + beads[j].collision_radius_um - dist;
                    if (ov <= 0 || dist <= 0) continue;
                    const Vec3 half = scale(r, 0.5 * ov * (1.0 + 1e-6) / dist);
                    pour.relocate(i, add(bi.bead.centre_um, half));
                    pour.relocate(j, sub(beads[j].bead.centre_um, half));
                }
            }
            for (std::size_t i = 0; i < n; ++i) moved = std::max(moved, norm(sub(beads[i].bead.centre_um, at_build[i])));
            if (moved > 0.45 * skin) rebuild();
            double worst = 0;
            for (std::size_t i = 0; i < n; ++i) worst = std::max(worst, pour.overlap(static_cast<int>(i), beads[i].bead.centre_um));
            if (worst <= p.overlap_tol_um) break;
            if (sweep > 20000) {
                throw NotConverged("phantom packing: overlaps of " + std::to_string(worst) +
                                   " um remain after relaxation (lower relax_gravity_rel)");
            }
        }
    }

    for (auto& b : beads) {
        if (b.bubble_radius_um > 0) b.bubble_centre_um = add(b.bead.centre_um, b.bubble_centre_um);
    }
    progress.report(1.0);
    return beads;
}

OverlapReport measure_overlaps(const std::vector<PhantomBead>& beads, const Container& c) {
    const ContainerGeometry geo(c);
    OverlapReport rep;
    rep.max_pair_um = -1e300;
    rep.max_wall_um = -1e300;
    CellGrid grid(Pourer::cell_size(beads));
    for (std::size_t i = 0; i < beads.size(); ++i) grid.insert(static_cast<int>(i), beads[i].bead.centre_um);
    std::vector<int> near;
    for (std::size_t i = 0; i < beads.size(); ++i) {
        const auto& b = beads[i];
        const double w = -geo.clearance(b.bead.centre_um, b.collision_radius_um);
        if (w > rep.max_wall_um) {
            rep.max_wall_um = w;
            rep.worst_wall_id = b.bead.id;
        }
        grid.around(b.bead.centre_um, near);
        for (int j : near) {
            if (j <= static_cast<int>(i)) continue;
            const double ov = b.collision_radius_um + beads[j].collision_radius_um -
                              norm(sub(b.bead.centre_um, beads[j].bead.centre_um));
            if (ov > rep.max_pair_um) {
                rep.max_pair_um = ov;
                rep.worst_pair_a = b.bead.id;
                rep.worst_pair_b = beads[j].bead.id;
            }
        }
    }
    return rep;
}

double packing_fraction(const BeadList& beads, const Container& c, double wall_margin_um, double z_lo_um,
                        double z_hi_um, int samples_per_axis) {
    const ContainerGeometry geo(c);
    const double rin = geo.radius - wall_margin_um;
    if (rin <= 0 || z_hi_um <= z_lo_um || samples_per_axis < 2) {
        throw InvalidInput("packing_fraction: empty region (radius " + std::to_string(rin) + " um, heights " +
                           std::to_string(z_lo_um) + ".." + std::to_string(z_hi_um) + " um)");
    }
    double rmax = 0;
    for (const auto& b : beads) rmax = std::max(rmax, b.radius_um);
    CellGrid grid(2.5 * rmax);
    for (std::size_t i = 0; i < beads.size(); ++i) grid.insert(static_cast<int>(i), beads[i].centre_um);
    Vec3 e1, e2;
    frame_of(geo.axis, e1, e2);
    // The axis point at the bottom plane's height.
    const double t0 = dot(sub(geo.hole, geo.axis_point), geo.axis);
    const Vec3 base = add(geo.axis_point, scale(geo.axis, t0));
    long inside = 0, total = 0;
    std::vector<int> near;
    const int m = samples_per_axis;
    for (int kz = 0; kz < m; ++kz) {
        const double h = z_lo_um + (z_hi_um - z_lo_um) * (kz + 0.5) / m;
        for (int ky = 0; ky < m; ++ky) {
            const double y = -rin + 2 * rin * (ky + 0.5) / m;
            for (int kx = 0; kx < m; ++kx) {
                const double x = -rin + 2 * rin * (kx + 0.5) / m;
                if (x * x + y * y > rin * rin) continue;
                const Vec3 pt = add(base, add(scale(geo.axis, h), add(scale(e1, x), scale(e2, y))));
                ++total;
                grid.around(pt, near);
                for (int j : near) {
                    const Vec3 d = sub(pt, beads[j].centre_um);
                    if (dot(d, d) <= beads[j].radius_um * beads[j].radius_um) {
                        ++inside;
                        break;
                    }
                }
            }
        }
    }
    return total ? static_cast<double>(inside) / static_cast<double>(total) : 0.0;
}

}  // namespace tomodem
