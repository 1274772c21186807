#include "tomodem/microstructure.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <unordered_map>

#include "tomodem/error.hpp"

namespace tomodem {

namespace {

using V = std::array<double, 3>;
double dot(const V& a, const V& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
V sub(const V& a, const V& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }

// 32-point Gauss-Legendre nodes and weights on [-1, 1] (positive half).
constexpr std::array<double, 16> kGlX = {
    0.0483076656877383, 0.1444719615827965, 0.2392873622521371, 0.3318686022821277, 0.4213512761306353,
    0.5068999089322294, 0.5877157572407623, 0.6630442669302152, 0.7321821187402897, 0.7944837959679424,
    0.8493676137325700, 0.8963211557660521, 0.9349060759377397, 0.9647622555875064, 0.9856115115452684,
    0.9972638618494816};
constexpr std::array<double, 16> kGlW = {
    0.0965400885147278, 0.0956387200792749, 0.0938443990808046, 0.0911738786957639, 0.0876520930044038,
    0.0833119242269467, 0.0781938957870703, 0.0723457941088485, 0.0658222227763618, 0.0586840934785355,
    0.0509980592623762, 0.0428358980222267, 0.0342738629130214, 0.0253920653092621, 0.0162743947309057,
    0.0070186100094701};

// Bead frame: height above the bottom plane along the axis, distance from the axis.
struct Local {
    double s, rho;
};

}  // namespace

double sphere_slab_volume(double c, double r, double z0, double z1) {
    const double a = std::max(z0, c - r), b = std::min(z1, c + r);
    if (b <= a) return 0.0;
    auto F = [&](double z) { return r * r * z - std::pow(z - c, 3) / 3.0; };
    return M_PI * (F(b) - F(a));
}

double disk_in_disk_area(double d, double a, double rho) {
    if (a <= 0 || rho <= 0) return 0.0;
    if (d >= a + rho) return 0.0;
    if (d <= std::fabs(rho - a)) return M_PI * std::pow(std::min(a, rho), 2);
    const double c1 = std::clamp((d * d + a * a - rho * rho) / (2 * d * a), -1.0, 1.0);
    const double c2 = std::clamp((d * d + rho * rho - a * a) / (2 * d * rho), -1.0, 1.0);
    const double k = (-d + a + rho) * (d + a - rho) * (d - a + rho) * (d + a + rho);
    return a * a * std::acos(c1) + rho * rho * std::acos(c2) - 0.5 * std::sqrt(std::max(0.0, k));
}

Microstructure analyse_microstructure(const BeadList& beads, const Container& c, const MicrostructureOptions& o) {
    if (beads.empty()) throw InvalidInput("microstructure: the bead list is empty");
    if (c.radius_um <= 0) throw InvalidInput("microstructure: container radius_um must be positive");
    Microstructure m;
    const std::size_t n = beads.size();

    // Radius statistics and histogram.
    std::vector<double> r(n);
    for (std::size_t i = 0; i < n; ++i) r[i] = beads[i].radius_um;
    m.mean_radius_um = std::accumulate(r.begin(), r.end(), 0.0) / n;
    double ss = 0;
    for (double x : r) ss += (x - m.mean_radius_um) * (x - m.mean_radius_um);
    m.sd_radius_um = n > 1 ? std::sqrt(ss / (n - 1)) : 0.0;
    m.min_radius_um = *std::min_element(r.begin(), r.end());
    m.max_radius_um = *std::max_element(r.begin(), r.end());
    {
        std::vector<double> sorted = r;
        std::sort(sorted.begin(), sorted.end());
        const double iqr = sorted[(3 * n) / 4] - sorted[n / 4];
        int bins = o.radius_bins;
        if (bins <= 0) {
            const double w = 2 * iqr / std::cbrt(static_cast<double>(n));
            bins = w > 0 ? static_cast<int>(std::ceil((m.max_radius_um - m.min_radius_um) / w)) : 1;
            bins = std::clamp(bins, 1, 200);
        }
        const double lo = m.min_radius_um, span = std::max(m.max_radius_um - lo, 1e-9), w = span / bins;
        m.radius_counts.assign(bins, 0.0);
        for (int b = 0; b < bins; ++b) m.radius_bin_centres_um.push_back(lo + (b + 0.5) * w);
        for (double x : r) m.radius_counts[std::min(bins - 1, static_cast<int>((x - lo) / w))] += 1;
        if (o.nominal_mean_um > 0 && o.nominal_sd_um > 0) {
            for (double x : m.radius_bin_centres_um) {
                const double z = (x - o.nominal_mean_um) / o.nominal_sd_um;
                m.radius_nominal_counts.push_back(n * w * std::exp(-0.5 * z * z) / (o.nominal_sd_um * std::sqrt(2 * M_PI)));
            }
        }
    }

    // Container frame.
    const V a = c.axis_dir, hole = c.hole_center(), p = c.axis_point_um, nb = c.bottom_normal;
    std::vector<Local> loc(n);
    double top = -INFINITY;
    for (std::size_t i = 0; i < n; ++i) {
        const V d = sub(beads[i].centre_um, p);
        const double along = dot(d, a);
        const V perp{d[0] - along * a[0], d[1] - along * a[1], d[2] - along * a[2]};
        loc[i] = {dot(sub(beads[i].centre_um, hole), a), std::sqrt(dot(perp, perp))};
        top = std::max(top, loc[i].s);
    }
    const double dmean = 2 * m.mean_radius_um;
    m.core_from_um = o.core_from_um >= 0 ? o.core_from_um : 2 * dmean;
    m.core_to_um = o.core_to_um >= 0 ? o.core_to_um : top - 2 * dmean;
    if (m.core_to_um <= m.core_from_um) m.core_from_um = 0, m.core_to_um = std::max(top, dmean);

    // Axial profile: exact spherical slabs over the cross-section (the hole
    // tube's below the bottom plane).
    const double axial_bin = o.axial_bin_um > 0 ? o.axial_bin_um : m.mean_radius_um / 4;
    if (o.axial_bin_um == 0 || o.wall_bin_um == 0) throw InvalidInput("microstructure: bin widths must be positive");
    double smin = INFINITY, smax = -INFINITY;
    for (std::size_t i = 0; i < n; ++i) smin = std::min(smin, loc[i].s - r[i]), smax = std::max(smax, loc[i].s + r[i]);
    const double s0 = std::floor(smin / axial_bin) * axial_bin;
    const int nax = std::max(1, static_cast<int>(std::ceil((smax - s0) / axial_bin)));
    if (nax > 1000000) throw InvalidInput("microstructure: the axial bin is too small for this packing");
    std::vector<double> solid(nax, 0.0);
    for (std::size_t i = 0; i < n; ++i) {
        const int b0 = std::max(0, static_cast<int>((loc[i].s - r[i] - s0) / axial_bin));
        const int b1 = std::min(nax - 1, static_cast<int>((loc[i].s + r[i] - s0) / axial_bin));
        for (int b = b0; b <= b1; ++b) solid[b] += sphere_slab_volume(loc[i].s, r[i], s0 + b * axial_bin, s0 + (b + 1) * axial_bin);
    }
    const double hole_r = c.hole_radius_um > 0 ? c.hole_radius_um : c.radius_um;
    for (int b = 0; b < nax; ++b) {
        const double z0 = s0 + b * axial_bin, z1 = z0 + axial_bin;
        // Cross-section R above the bottom plane, the hole's below it.
        const double above = std::max(0.0, z1 - std::max(z0, 0.0)), below = std::max(0.0, std::min(z1, 0.0) - z0);
        const double vol = M_PI * (c.radius_um * c.radius_um * above + hole_r * hole_r * below);
        m.axial.position_um.push_back(0.5 * (z0 + z1));
        m.axial.packing_fraction.push_back(vol > 0 ? solid[b] / vol : 0.0);
    }

    // Wall profile within the core heights: z-slices of each sphere are disks;
    // their area in the annulus [R - w1, R - w0] is integrated by Gauss-Legendre.
    const double wall_bin = o.wall_bin_um > 0 ? o.wall_bin_um : m.mean_radius_um / 20;
    const int nw = std::max(1, static_cast<int>(std::ceil(c.radius_um / wall_bin)));
    if (nw > 100000) throw InvalidInput("microstructure: the wall bin is too small for this container");
    std::vector<double> wsolid(nw, 0.0);
    const double zlo = m.core_from_um, zhi = m.core_to_um;
    double core_solid = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        const double a0 = std::max(-r[i], zlo - loc[i].s), a1 = std::min(r[i], zhi - loc[i].s);
        if (a1 <= a0) continue;
        core_solid += sphere_slab_volume(0, r[i], a0, a1);
        const double half = 0.5 * (a1 - a0), mid = 0.5 * (a1 + a0);
        const double wmin = c.radius_um - loc[i].rho - r[i], wmax = c.radius_um - loc[i].rho + r[i];
        const int b0 = std::max(0, static_cast<int>(std::floor(wmin / wall_bin)));
        const int b1 = std::min(nw - 1, static_cast<int>(std::floor(wmax / wall_bin)));
        for (int q = 0; q < 32; ++q) {
            const double t = mid + half * (q < 16 ? -kGlX[15 - q] : kGlX[q - 16]);
            const double wq = half * (q < 16 ? kGlW[15 - q] : kGlW[q - 16]);
            const double disk = std::sqrt(std::max(0.0, r[i] * r[i] - t * t));
            double inner_prev = disk_in_disk_area(loc[i].rho, disk, c.radius_um - b0 * wall_bin);
            for (int b = b0; b <= b1; ++b) {
                const double inner = disk_in_disk_area(loc[i].rho, disk, std::max(0.0, c.radius_um - (b + 1) * wall_bin));
                wsolid[b] += wq * (inner_prev - inner);
                inner_prev = inner;
            }
        }
    }
    const double height = zhi - zlo;
    for (int b = 0; b < nw; ++b) {
        const double ro = c.radius_um - b * wall_bin, ri = std::max(0.0, c.radius_um - (b + 1) * wall_bin);
        const double vol = M_PI * (ro * ro - ri * ri) * height;
        m.wall.position_um.push_back((b + 0.5) * wall_bin);
        m.wall.packing_fraction.push_back(vol > 0 ? wsolid[b] / vol : 0.0);
    }
    m.core_packing_fraction = core_solid / (M_PI * c.radius_um * c.radius_um * height);

    // Contacts within the gap, found on a cell grid sized from the largest bead.
    m.contact_gap_um = o.contact_gap_um >= 0 ? o.contact_gap_um : 0.02 * m.mean_radius_um;
    const double cell = 2 * m.max_radius_um + m.contact_gap_um;
    std::unordered_map<long long, std::vector<std::size_t>> grid;
    auto key = [](long long x, long long y, long long z) { return (x * 73856093LL) ^ (y * 19349663LL) ^ (z * 83492791LL); };
    std::vector<std::array<long long, 3>> cells(n);
    for (std::size_t i = 0; i < n; ++i) {
        for (int d = 0; d < 3; ++d) cells[i][d] = static_cast<long long>(std::floor(beads[i].centre_um[d] / cell));
        grid[key(cells[i][0], cells[i][1], cells[i][2])].push_back(i);
    }
    m.coordination.assign(n, 0);
    m.wall_contacts.assign(n, 0);
    for (std::size_t i = 0; i < n; ++i) {
        for (int dx = -1; dx <= 1; ++dx)
            for (int dy = -1; dy <= 1; ++dy)
                for (int dz = -1; dz <= 1; ++dz) {
                    const auto it = grid.find(key(cells[i][0] + dx, cells[i][1] + dy, cells[i][2] + dz));
                    if (it == grid.end()) continue;
                    for (std::size_t j : it->second) {
                        if (j <= i || cells[j][0] != cells[i][0] + dx || cells[j][1] != cells[i][1] + dy ||
                            cells[j][2] != cells[i][2] + dz)
                            continue;
                        const V d = sub(beads[i].centre_um, beads[j].centre_um);
                        const double gap = std::sqrt(dot(d, d)) - r[i] - r[j];
                        if (gap > m.contact_gap_um) continue;
                        ++m.coordination[i];
                        ++m.coordination[j];
                        m.contacts.push_back({std::min(beads[i].id, beads[j].id), std::max(beads[i].id, beads[j].id), gap});
                    }
                }
        if (c.radius_um - loc[i].rho - r[i] <= m.contact_gap_um) ++m.wall_contacts[i];
        if (dot(sub(beads[i].centre_um, c.bottom_point_um), nb) - r[i] <= m.contact_gap_um &&
            dot(sub(beads[i].centre_um, c.bottom_point_um), nb) > 0)
            ++m.wall_contacts[i];
    }
    std::sort(m.contacts.begin(), m.contacts.end(),
              [](const Contact& x, const Contact& y) { return x.id_a != y.id_a ? x.id_a < y.id_a : x.id_b < y.id_b; });
    long long total = 0;
    for (std::size_t i = 0; i < n; ++i) {
        if (loc[i].s < zlo || loc[i].s > zhi) continue;
        const int z = m.coordination[i];
        if (static_cast<int>(m.core_coordination_histogram.size()) <= z) m.core_coordination_histogram.resize(z + 1, 0);
        ++m.core_coordination_histogram[z];
        total += z;
        ++m.core_beads;
    }
    m.core_mean_coordination = m.core_beads ? static_cast<double>(total) / m.core_beads : 0.0;
    return m;
}

}  // namespace tomodem
