// Watershed by flooding with h-dynamics merging; see tomodem/watershed.hpp.
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "tomodem/watershed.hpp"

namespace tomodem {

namespace {

struct Basins {
    std::vector<std::uint32_t> parent{0};  // basin 0 unused (background)
    std::vector<std::uint32_t> peak{0};    // highest level of the basin

    std::uint32_t open(std::uint32_t level) {
        const auto b = static_cast<std::uint32_t>(parent.size());
        parent.push_back(b);
        peak.push_back(level);
        return b;
    }
    std::uint32_t find(std::uint32_t b) {
        std::uint32_t r = b;
        while (parent[r] != r) r = parent[r];
        while (parent[b] != r) {
            const std::uint32_t next = parent[b];
            parent[b] = r;
            b = next;
        }
        return r;
    }
};

// Flooding of the voxels selected by `inside`, in decreasing quantised level.
template <class Inside>
WatershedResult flood(const Volume<float>& dist, const WatershedOptions& options, const Progress& progress,
                      Inside inside) {
    const Dims d = dist.dims();
    const Spacing sp = dist.spacing();
    if (!(options.h_um >= 0.0) || !std::isfinite(options.h_um)) {
        throw InvalidInput("watershed: h must be a finite non-negative number of micrometres, got " +
                           std::to_string(options.h_um));
    }
    if (d.count() >= std::numeric_limits<std::uint32_t>::max()) {
        throw ResourceLimit("watershed: " + std::to_string(d.count()) +
                            " voxels exceed 32-bit indexing; detect at a coarser scale (--downsample 2 or more)");
    }
    const double q = options.quantum_um > 0 ? options.quantum_um : 0.1 * std::min({sp.x, sp.y, sp.z});
    const std::size_t n = d.count();
    const float* D = dist.data();

    // Quantised levels, 1.. for the selected foreground.
    std::uint32_t max_level = 0;
    for (std::size_t p = 0; p < n; ++p) {
        if (!inside(p) || !(D[p] > 0.0f)) continue;
        if (!std::isfinite(D[p])) {
            throw InvalidInput("watershed: the distance map is infinite: the binary image has no background "
                               "(all glass?), so no bead can be separated");
        }
        max_level = std::max(max_level, static_cast<std::uint32_t>(D[p] / q) + 1);
    }
    auto level_of = [&](std::size_t p) { return static_cast<std::uint32_t>(D[p] / q) + 1; };
    // Counting sort, descending level, raster order within a level.
    std::vector<std::uint32_t> start(std::size_t(max_level) + 2, 0);
    for (std::size_t p = 0; p < n; ++p)
        if (inside(p) && D[p] > 0.0f) ++start[max_level - level_of(p) + 1];
    for (std::size_t l = 1; l < start.size(); ++l) start[l] += start[l - 1];
    std::vector<std::uint32_t> order(start.back());
    {
        std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
        for (std::size_t p = 0; p < n; ++p)
            if (inside(p) && D[p] > 0.0f) order[fill[max_level - level_of(p)]++] = static_cast<std::uint32_t>(p);
    }
    progress.report(0.1);

    // A basin of dynamic 0 (a plateau fragment reached before the rest of
    // its plateau) always merges, whatever h.
    const auto h_levels = std::max<std::uint32_t>(1, static_cast<std::uint32_t>(std::ceil(options.h_um / q - 1e-9)));
    WatershedResult res;
    res.labels = LabelVolume(d, sp, 0u);
    std::uint32_t* L = res.labels.data();
    Basins basins;
    const std::ptrdiff_t sx = 1, sy = static_cast<std::ptrdiff_t>(d.nx), sz = static_cast<std::ptrdiff_t>(d.slice());
    std::vector<std::ptrdiff_t> offsets;
    std::vector<std::array<int, 3>> steps;
    for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
                const int m = std::abs(dx) + std::abs(dy) + std::abs(dz);
                if (m == 0 || (!options.connectivity26 && m != 1)) continue;
                steps.push_back({dx, dy, dz});
                offsets.push_back(dx * sx + dy * sy + dz * sz);
            }
    std::vector<std::uint32_t> roots;
    const std::size_t total = order.size();
    // The level of order[t] is its bucket's (bucket b: level max_level - b):
    // reading the distance of voxels scattered over the volume again cost a
    // cache miss per voxel.
    std::size_t bucket = 0;
    constexpr std::size_t kAhead = 8;
    std::vector<std::ptrdiff_t> row_offsets;  // the rows (dx = 0) the neighbourhood spans
    for (std::size_t s = 0; s < offsets.size(); ++s)
        if (steps[s][0] == 0) row_offsets.push_back(offsets[s]);
    row_offsets.push_back(0);
    for (std::size_t t = 0; t < total; ++t) {
        if ((t & 0xFFFFF) == 0) progress.report(0.1 + 0.8 * double(t) / double(total));
        while (t >= start[bucket + 1]) ++bucket;
        if (t + kAhead < total) {
            // The labels about a voxel further down the order, fetched ahead.
            const auto pa = static_cast<std::ptrdiff_t>(order[t + kAhead]);
            for (const std::ptrdiff_t o : row_offsets)
                if (pa + o >= 0 && pa + o < static_cast<std::ptrdiff_t>(n)) __builtin_prefetch(L + pa + o);
        }
        const std::uint32_t p = order[t];
        const auto level = static_cast<std::uint32_t>(max_level - bucket);
        const std::size_t i = p % d.nx, j = (p / d.nx) % d.ny, k = p / d.slice();
        roots.clear();
        // Neighbours mostly carry one label: its root is looked up once.
        std::uint32_t last_b = 0, last_r = 0;
        auto visit = [&](std::uint32_t b) {
            if (b == 0) return;
            if (b != last_b) last_b = b, last_r = basins.find(b);
            if (std::find(roots.begin(), roots.end(), last_r) == roots.end()) roots.push_back(last_r);
        };
        if (i > 0 && j > 0 && k > 0 && i + 1 < d.nx && j + 1 < d.ny && k + 1 < d.nz) {
            for (const std::ptrdiff_t o : offsets) visit(L[static_cast<std::ptrdiff_t>(p) + o]);
        } else {
            for (std::size_t s = 0; s < offsets.size(); ++s) {
                const auto& st = steps[s];
                if ((st[0] < 0 && i == 0) || (st[0] > 0 && i + 1 == d.nx) || (st[1] < 0 && j == 0) ||
                    (st[1] > 0 && j + 1 == d.ny) || (st[2] < 0 && k == 0) || (st[2] > 0 && k + 1 == d.nz))
                    continue;
                visit(L[p + offsets[s]]);
            }
        }
        if (roots.empty()) {
            L[p] = basins.open(level);
            ++res.basins_opened;
            continue;
        }
        std::uint32_t best = roots[0];
        for (const std::uint32_t r : roots) {
            if (basins.peak[r] > basins.peak[best] || (basins.peak[r] == basins.peak[best] && r < best)) best = r;
        }
        for (const std::uint32_t r : roots) {
            if (r != best && basins.peak[r] - level < h_levels) basins.parent[r] = best;
        }
        L[p] = best;
    }
    progress.report(0.9);

    // Final labels: roots renumbered in raster order of first appearance.
    std::vector<std::uint32_t> final_of(basins.parent.size(), 0);
    std::uint32_t next = 0;
    for (std::size_t p = 0; p < n; ++p) {
        if (L[p] == 0) continue;
        const std::uint32_t r = basins.find(L[p]);
        if (final_of[r] == 0) final_of[r] = ++next;
        L[p] = final_of[r];
    }
    res.count = next;
    progress.report(1.0);
    return res;
}

}  // namespace

WatershedResult watershed(const Volume<float>& dist, const WatershedOptions& options, const Progress& progress) {
    return flood(dist, options, progress, [](std::size_t) { return true; });
}

}  // namespace tomodem
