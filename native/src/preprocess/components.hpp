// 6-connected components of a volume's member voxels, labelled by row runs
// (the binary clean-up of preprocess: small glass pieces, enclosed air, the
// bright container parts). Each row's runs of members are joined (union-find)
// with the overlapping runs of the row before it and of the same row in the
// slice before. Far faster than a voxel-by-voxel search: the bead pile is one
// component of millions of voxels but of only a few hundred thousand runs.
#pragma once

#include <algorithm>
#include <cstdint>
#include <utility>
#include <vector>

#include "tomodem/volume.hpp"

namespace tomodem {

struct Run {
    std::uint32_t a, b;  // first and last x of the run
};
struct Components {
    std::vector<Run> runs;               // by row (k ny + j), then x
    std::vector<std::size_t> row_first;  // runs of row r: [row_first[r], row_first[r + 1])
    std::vector<std::uint32_t> root;     // per run, its component's root run
    std::vector<std::uint64_t> size;     // per root run, the component's voxels
    std::vector<uint8_t> open;           // per root run
};

// member(p): voxel p belongs to a component. A component is open when one of
// its voxels has a face neighbour q with opens(q) (a non-member), or, with
// border_opens, lies on the image border.
template <class Member, class Opens>
Components label_components(const Dims& d, Member member, Opens opens, bool border_opens) {
    const std::size_t rows = d.ny * d.nz, nx = d.nx;
    Components c;
    c.row_first.assign(rows + 1, 0);
    {
        std::vector<std::vector<Run>> per_row(rows);
#pragma omp parallel for schedule(static)
        for (std::ptrdiff_t r = 0; r < static_cast<std::ptrdiff_t>(rows); ++r) {
            const std::size_t base = std::size_t(r) * nx;
            std::size_t i = 0;
            while (i < nx) {
                while (i < nx && !member(base + i)) ++i;
                if (i == nx) break;
                const std::size_t a = i;
                while (i < nx && member(base + i)) ++i;
                per_row[r].push_back({static_cast<std::uint32_t>(a), static_cast<std::uint32_t>(i - 1)});
            }
        }
        for (std::size_t r = 0; r < rows; ++r) c.row_first[r + 1] = c.row_first[r] + per_row[r].size();
        c.runs.reserve(c.row_first[rows]);
        for (auto& v : per_row) c.runs.insert(c.runs.end(), v.begin(), v.end());
    }
    const std::size_t n = c.runs.size();
    std::vector<std::uint32_t> parent(n);
    for (std::size_t t = 0; t < n; ++t) parent[t] = static_cast<std::uint32_t>(t);
    auto find = [&](std::uint32_t x) {
        while (parent[x] != x) x = parent[x] = parent[parent[x]];
        return x;
    };
    auto unite = [&](std::uint32_t x, std::uint32_t y) {
        x = find(x), y = find(y);
        if (x != y) parent[std::max(x, y)] = std::min(x, y);
    };
    // Joins the overlapping runs of rows r and q.
    auto join = [&](std::size_t r, std::size_t q) {
        std::size_t s = c.row_first[r], t = c.row_first[q];
        const std::size_t se = c.row_first[r + 1], te = c.row_first[q + 1];
        while (s < se && t < te) {
            const Run &A = c.runs[s], &B = c.runs[t];
            if (A.a <= B.b && B.a <= A.b) unite(static_cast<std::uint32_t>(s), static_cast<std::uint32_t>(t));
            if (A.b < B.b) ++s;
            else ++t;
        }
    };
    for (std::size_t k = 0; k < d.nz; ++k)
        for (std::size_t j = 0; j < d.ny; ++j) {
            const std::size_t r = k * d.ny + j;
            if (j > 0) join(r, r - 1);
            if (k > 0) join(r, r - d.ny);
        }
    c.root.resize(n);
    c.size.assign(n, 0);
    c.open.assign(n, 0);
    // Whether a voxel of row q in [a, b] opens its neighbour.
    auto opens_in = [&](std::size_t q, std::uint32_t a, std::uint32_t b) {
        for (std::uint32_t x = a; x <= b; ++x)
            if (opens(q * nx + x)) return true;
        return false;
    };
    for (std::size_t k = 0; k < d.nz; ++k)
        for (std::size_t j = 0; j < d.ny; ++j) {
            const std::size_t r = k * d.ny + j;
            for (std::size_t t = c.row_first[r]; t < c.row_first[r + 1]; ++t) {
                const Run& R = c.runs[t];
                const std::uint32_t root = find(static_cast<std::uint32_t>(t));
                c.root[t] = root;
                c.size[root] += R.b - R.a + 1;
                if (c.open[root]) continue;
                const bool border = j == 0 || k == 0 || j + 1 == d.ny || k + 1 == d.nz || R.a == 0 || R.b + 1 == nx;
                bool open = border_opens && border;
                if (!open) {
                    const std::size_t base = r * nx;
                    open = (R.a > 0 && opens(base + R.a - 1)) || (R.b + 1 < nx && opens(base + R.b + 1)) ||
                           (j > 0 && opens_in(r - 1, R.a, R.b)) || (j + 1 < d.ny && opens_in(r + 1, R.a, R.b)) ||
                           (k > 0 && opens_in(r - d.ny, R.a, R.b)) || (k + 1 < d.nz && opens_in(r + d.ny, R.a, R.b));
                }
                if (open) c.open[root] = 1;
            }
        }
    return c;
}

// Sets to value every voxel (of the volume at data, rows of nx) of the
// components keep(size, open) selects; returns {components, voxels}.
template <class Keep>
std::pair<std::uint64_t, std::uint64_t> set_components(uint8_t* data, std::size_t nx, const Components& c, uint8_t value,
                                                       Keep keep) {
    std::uint64_t comps = 0, voxels = 0;
    const std::size_t rows = c.row_first.size() - 1;
    for (std::size_t t = 0; t < c.runs.size(); ++t)
        if (c.root[t] == t && keep(c.size[t], c.open[t] != 0)) ++comps, voxels += c.size[t];
    for (std::size_t r = 0; r < rows; ++r)
        for (std::size_t t = c.row_first[r]; t < c.row_first[r + 1]; ++t) {
            const std::uint32_t root = c.root[t];
            if (!keep(c.size[root], c.open[root] != 0)) continue;
            std::fill(data + r * nx + c.runs[t].a, data + r * nx + c.runs[t].b + 1, value);
        }
    return {comps, voxels};
}

}  // namespace tomodem
