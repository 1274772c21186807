#include "tomodem/render.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "tomodem/error.hpp"
#include "tomodem/io.hpp"
#include "tomodem/plot.hpp"

namespace tomodem {

namespace {

// Slices per slab: about 32 M voxels at a time.
std::size_t slab_slices(const Dims& d) {
    return std::max<std::size_t>(1, std::min<std::size_t>(d.nz, (std::size_t{32} << 20) / std::max<std::size_t>(1, d.slice())));
}

// Beads in order of their lowest z, so each slab visits only those it cuts.
struct ZIndex {
    std::vector<std::size_t> order;
    double max_r = 0.0;
    explicit ZIndex(const BeadList& beads) : order(beads.size()) {
        std::iota(order.begin(), order.end(), 0);
        std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
            return beads[a].centre_um[2] - beads[a].radius_um < beads[b].centre_um[2] - beads[b].radius_um;
        });
        for (const auto& b : beads) max_r = std::max(max_r, b.radius_um);
    }
};

// Visits the voxels (i, j, local k) of slab [k0, k0+count) whose centres lie
// within radius + margin of the bead; f(index in slab, squared distance).
template <class F>
void for_bead_voxels(const Bead& b, double margin, const RenderGrid& g, std::size_t k0, std::size_t count, F&& f) {
    const double R = b.radius_um + margin;
    const auto& c = b.centre_um;
    const Spacing& s = g.spacing;
    auto lo = [](double v, double sp) { return static_cast<long>(std::ceil(v / sp - 0.5)); };
    auto hi = [](double v, double sp) { return static_cast<long>(std::floor(v / sp - 0.5)); };
    const long i0 = std::max(0L, lo(c[0] - R, s.x)), i1 = std::min(static_cast<long>(g.dims.nx) - 1, hi(c[0] + R, s.x));
    const long j0 = std::max(0L, lo(c[1] - R, s.y)), j1 = std::min(static_cast<long>(g.dims.ny) - 1, hi(c[1] + R, s.y));
    const long ka = std::max(static_cast<long>(k0), lo(c[2] - R, s.z));
    const long kb = std::min(static_cast<long>(k0 + count) - 1, hi(c[2] + R, s.z));
    for (long k = ka; k <= kb; ++k) {
        const double dz = (k + 0.5) * s.z - c[2];
        for (long j = j0; j <= j1; ++j) {
            const double dy = (j + 0.5) * s.y - c[1];
            const double dyz = dy * dy + dz * dz;
            if (dyz > R * R) continue;
            for (long i = i0; i <= i1; ++i) {
                const double dx = (i + 0.5) * s.x - c[0];
                const double d2 = dx * dx + dyz;
                if (d2 <= R * R) f(((k - static_cast<long>(k0)) * g.dims.ny + j) * g.dims.nx + i, d2);
            }
        }
    }
}

void check_grid(const RenderGrid& g) {
    if (g.dims.nx == 0 || g.dims.ny == 0 || g.dims.nz == 0) throw InvalidInput("render: the grid is empty");
    if (!(g.spacing.x > 0 && g.spacing.y > 0 && g.spacing.z > 0)) throw InvalidInput("render: voxel size must be positive");
}

}  // namespace

RenderGrid grid_of_tiff(const std::string& path) {
    const TiffStackInfo info = read_tiff_info(path);
    return {info.dims, info.spacing};
}

void render_label_slab(const BeadList& beads, const RenderGrid& grid, std::size_t k0, std::size_t count,
                       std::vector<std::uint32_t>& out) {
    out.assign(grid.dims.slice() * count, 0);
    std::vector<float> best(out.size(), std::numeric_limits<float>::infinity());
    const double z0 = k0 * grid.spacing.z, z1 = (k0 + count) * grid.spacing.z;
    for (std::size_t n = 0; n < beads.size(); ++n) {
        const Bead& b = beads[n];
        if (b.centre_um[2] + b.radius_um < z0 || b.centre_um[2] - b.radius_um > z1) continue;
        const double r2 = b.radius_um * b.radius_um;
        for_bead_voxels(b, 0.0, grid, k0, count, [&](std::size_t idx, double d2) {
            const float rel = static_cast<float>(d2 / r2);  // nearest centre, relative to the radius
            if (rel < best[idx]) best[idx] = rel, out[idx] = static_cast<std::uint32_t>(n + 1);
        });
    }
}

void render_beads(const BeadList& beads, const RenderGrid& grid, RenderKind kind, const std::string& out_path,
                  const Progress& progress) {
    check_grid(grid);
    std::int64_t max_id = 0;
    for (const auto& b : beads) max_id = std::max(max_id, b.id);
    if (kind == RenderKind::Labels && max_id > (1 << 24)) {
        throw InvalidInput("render: bead id " + std::to_string(max_id) + " is above 2^24, which 32-bit float labels cannot hold exactly");
    }
    const VoxelType type = kind == RenderKind::Binary ? VoxelType::U8 : (max_id <= 65535 ? VoxelType::U16 : VoxelType::F32);
    TiffStackWriter out(out_path, grid.dims, type, grid.spacing);
    const std::size_t step = slab_slices(grid.dims);
    std::vector<std::uint32_t> labels;
    for (std::size_t k0 = 0; k0 < grid.dims.nz; k0 += step) {
        const std::size_t n = std::min(step, grid.dims.nz - k0);
        render_label_slab(beads, grid, k0, n, labels);
        if (type == VoxelType::U8) {
            std::vector<std::uint8_t> v(labels.size());
            for (std::size_t i = 0; i < v.size(); ++i) v[i] = labels[i] ? 255 : 0;
            out.write_slices(v.data(), n);
        } else if (type == VoxelType::U16) {
            std::vector<std::uint16_t> v(labels.size());
            for (std::size_t i = 0; i < v.size(); ++i) v[i] = labels[i] ? static_cast<std::uint16_t>(beads[labels[i] - 1].id) : 0;
            out.write_slices(v.data(), n);
        } else {
            std::vector<float> v(labels.size());
            for (std::size_t i = 0; i < v.size(); ++i) v[i] = labels[i] ? static_cast<float>(beads[labels[i] - 1].id) : 0.f;
            out.write_slices(v.data(), n);
        }
        progress.report(static_cast<double>(k0 + n) / grid.dims.nz);
    }
    out.finish();
}

DiscrepancyResult sphere_discrepancy(const BeadList& beads, const std::string& binary_path, const std::string& diff_path,
                                     double shell_um, const Progress& progress) {
    TiffSlabReader in(binary_path);
    const RenderGrid grid{in.info().dims, in.info().spacing};
    check_grid(grid);
    if (in.info().type != VoxelType::U8) throw InvalidInput(binary_path + ": a binary stage image must be 8-bit");
    const double shell = shell_um >= 0 ? shell_um : 3 * std::max({grid.spacing.x, grid.spacing.y, grid.spacing.z});
    const double voxel_um3 = grid.spacing.x * grid.spacing.y * grid.spacing.z;
    DiscrepancyResult res;
    res.beads.resize(beads.size());
    for (std::size_t n = 0; n < beads.size(); ++n) res.beads[n].id = beads[n].id, res.beads[n].radius_um = beads[n].radius_um;
    std::unique_ptr<TiffStackWriter> diff;
    if (!diff_path.empty()) diff = std::make_unique<TiffStackWriter>(diff_path, grid.dims, VoxelType::U8, grid.spacing);
    const std::size_t step = slab_slices(grid.dims);
    std::vector<std::uint32_t> labels;
    std::vector<std::uint8_t> image(grid.dims.slice() * step);
    for (std::size_t k0 = 0; k0 < grid.dims.nz; k0 += step) {
        const std::size_t n = std::min(step, grid.dims.nz - k0);
        in.read_raw(k0, n, image.data());
        render_label_slab(beads, grid, k0, n, labels);
        // Uncovered glass goes to the bead whose surface is nearest, within the shell.
        std::vector<float> owner_gap(labels.size(), std::numeric_limits<float>::infinity());
        std::vector<std::uint32_t> owner(labels.size(), 0);
        const double z0 = k0 * grid.spacing.z, z1 = (k0 + n) * grid.spacing.z;
        for (std::size_t b = 0; b < beads.size(); ++b) {
            const Bead& bd = beads[b];
            if (bd.centre_um[2] + bd.radius_um + shell < z0 || bd.centre_um[2] - bd.radius_um - shell > z1) continue;
            for_bead_voxels(bd, shell, grid, k0, n, [&](std::size_t idx, double d2) {
                if (labels[idx] || !image[idx]) return;
                const float gap = static_cast<float>(std::sqrt(d2) - bd.radius_um);
                if (gap < owner_gap[idx]) owner_gap[idx] = gap, owner[idx] = static_cast<std::uint32_t>(b + 1);
            });
        }
        std::vector<std::uint8_t> d(diff ? labels.size() : 0);
        for (std::size_t idx = 0; idx < labels.size(); ++idx) {
            if (labels[idx]) {
                auto& e = res.beads[labels[idx] - 1];
                ++e.sphere_voxels;
                if (!image[idx]) ++e.missing_voxels;
            } else if (owner[idx]) {
                ++res.beads[owner[idx] - 1].extra_voxels;
            }
            if (diff) d[idx] = labels[idx] && !image[idx] ? 128 : (!labels[idx] && image[idx] ? 255 : 0);
        }
        if (diff) diff->write_slices(d.data(), n);
        progress.report(static_cast<double>(k0 + n) / grid.dims.nz);
    }
    if (diff) diff->finish();
    double sum_dv = 0, sum_rel = 0, sum_dr = 0, sum_dx = 0;
    for (auto& e : res.beads) {
        e.discrepancy_um3 = (e.missing_voxels + e.extra_voxels) * voxel_um3;
        const double area = 4 * M_PI * e.radius_um * e.radius_um;
        e.dr_est_um = e.discrepancy_um3 / area;          // eq. (1) as read in render.hpp
        e.dx_est_um = e.discrepancy_um3 / (area / 2);    // eq. (2)
        sum_dv += e.discrepancy_um3;
        sum_rel += e.discrepancy_um3 / (4.0 / 3 * M_PI * std::pow(e.radius_um, 3));
        sum_dr += e.dr_est_um, sum_dx += e.dx_est_um;
    }
    if (!beads.empty()) {
        const double nb = static_cast<double>(beads.size());
        res.mean_discrepancy_um3 = sum_dv / nb, res.mean_relative_discrepancy = sum_rel / nb;
        res.mean_dr_est_um = sum_dr / nb, res.mean_dx_est_um = sum_dx / nb;
    }
    return res;
}

DifferenceResult beads_difference(const BeadList& first, const BeadList& second, const RenderGrid& grid,
                                  const std::string& diff_path, const std::string& cut_png, double cut_y_um,
                                  const Progress& progress) {
    check_grid(grid);
    DifferenceResult res;
    TiffStackWriter out(diff_path, grid.dims, VoxelType::U8, grid.spacing);
    const long cut_j = std::clamp(static_cast<long>(std::floor(cut_y_um / grid.spacing.y)), 0L, static_cast<long>(grid.dims.ny) - 1);
    std::vector<std::uint8_t> cut(grid.dims.nx * grid.dims.nz * 3, 255);
    const std::size_t step = slab_slices(grid.dims);
    std::vector<std::uint32_t> a, b;
    for (std::size_t k0 = 0; k0 < grid.dims.nz; k0 += step) {
        const std::size_t n = std::min(step, grid.dims.nz - k0);
        render_label_slab(first, grid, k0, n, a);
        render_label_slab(second, grid, k0, n, b);
        std::vector<std::uint8_t> d(a.size());
        for (std::size_t i = 0; i < a.size(); ++i) {
            d[i] = a[i] && !b[i] ? 128 : (!a[i] && b[i] ? 255 : 0);
            res.only_first_voxels += d[i] == 128;
            res.only_second_voxels += d[i] == 255;
            res.both_voxels += a[i] && b[i];
        }
        for (std::size_t k = 0; k < n; ++k)
            for (std::size_t i = 0; i < grid.dims.nx; ++i) {
                const std::size_t idx = (k * grid.dims.ny + cut_j) * grid.dims.nx + i;
                // Slice 0 is the lowest: draw it at the bottom of the picture.
                auto* px = &cut[((grid.dims.nz - 1 - (k0 + k)) * grid.dims.nx + i) * 3];
                if (a[idx] && b[idx]) px[0] = px[1] = px[2] = 150;
                else if (a[idx]) px[0] = 214, px[1] = 39, px[2] = 40;
                else if (b[idx]) px[0] = 31, px[1] = 119, px[2] = 180;
            }
        out.write_slices(d.data(), n);
        progress.report(static_cast<double>(k0 + n) / grid.dims.nz);
    }
    out.finish();
    res.difference_volume_um3 = (res.only_first_voxels + res.only_second_voxels) * grid.spacing.x * grid.spacing.y * grid.spacing.z;
    if (!cut_png.empty()) {
        const auto png = encode_png_rgb(cut, static_cast<int>(grid.dims.nx), static_cast<int>(grid.dims.nz));
        write_file_atomic(cut_png, std::string(png.begin(), png.end()));
    }
    return res;
}

}  // namespace tomodem
