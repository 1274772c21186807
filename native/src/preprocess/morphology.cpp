// Binary clean-up: opening, small components (splashes), enclosed air
// (bubbles), bead size from volume and surface. See tomodem/preprocess.hpp.
#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "tomodem/preprocess.hpp"

namespace tomodem {

namespace {

// 6-connected components of the member voxels ((binary != 0) == fg and not
// excluded), labelled by row runs: each row's runs of members are joined
// (union-find) with the overlapping runs of the row before it and of the
// same row in the slice before. A component is open when one of its voxels
// lies on the image border or has an excluded face neighbour. Far faster
// than a voxel-by-voxel search: the bead pile is one component of millions
// of voxels but of only a few hundred thousand runs.
struct Run {
    std::uint32_t a, b;  // first and last x of the run
};
struct Components {
    std::vector<Run> runs;                 // by row (k ny + j), then x
    std::vector<std::size_t> row_first;    // runs of row r: [row_first[r], row_first[r + 1])
    std::vector<std::uint32_t> root;       // per run, its component's root run
    std::vector<std::uint64_t> size;       // per root run, the component's voxels
    std::vector<uint8_t> open;             // per root run
};

std::vector<Run> row_runs(const uint8_t* row, std::size_t nx, bool fg, const uint8_t* excluded_row) {
    std::vector<Run> out;
    std::size_t i = 0;
    auto member = [&](std::size_t x) { return (row[x] != 0) == fg && !(excluded_row && excluded_row[x]); };
    while (i < nx) {
        while (i < nx && !member(i)) ++i;
        if (i == nx) break;
        const std::size_t a = i;
        while (i < nx && member(i)) ++i;
        out.push_back({static_cast<std::uint32_t>(a), static_cast<std::uint32_t>(i - 1)});
    }
    return out;
}

Components label_components(const Volume<uint8_t>& b, bool fg, const std::vector<uint8_t>* excluded) {
    const Dims d = b.dims();
    const std::size_t rows = d.ny * d.nz;
    Components c;
    c.row_first.assign(rows + 1, 0);
    {
        std::vector<std::vector<Run>> per_row(rows);
#pragma omp parallel for schedule(static)
        for (std::ptrdiff_t r = 0; r < static_cast<std::ptrdiff_t>(rows); ++r)
            per_row[r] = row_runs(b.data() + std::size_t(r) * d.nx, d.nx, fg,
                                  excluded ? excluded->data() + std::size_t(r) * d.nx : nullptr);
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
    const uint8_t* ex = excluded ? excluded->data() : nullptr;
    // Whether an excluded voxel of row q lies in [a, b].
    auto excluded_in = [&](std::size_t q, std::uint32_t a, std::uint32_t b) {
        const uint8_t* e = ex + q * d.nx;
        for (std::uint32_t x = a; x <= b; ++x)
            if (e[x]) return true;
        return false;
    };
    for (std::size_t k = 0; k < d.nz; ++k)
        for (std::size_t j = 0; j < d.ny; ++j) {
            const std::size_t r = k * d.ny + j;
            const bool border_row = j == 0 || k == 0 || j + 1 == d.ny || k + 1 == d.nz;
            for (std::size_t t = c.row_first[r]; t < c.row_first[r + 1]; ++t) {
                const Run& R = c.runs[t];
                const std::uint32_t root = find(static_cast<std::uint32_t>(t));
                c.root[t] = root;
                c.size[root] += R.b - R.a + 1;
                bool open = border_row || R.a == 0 || R.b + 1 == d.nx;
                if (!open && ex) {
                    const std::uint8_t* e = ex + r * d.nx;
                    open = e[R.a - 1] || e[R.b + 1] || excluded_in(r - 1, R.a, R.b) || excluded_in(r + 1, R.a, R.b) ||
                           excluded_in(r - d.ny, R.a, R.b) || excluded_in(r + d.ny, R.a, R.b);
                }
                if (open) c.open[root] = 1;
            }
        }
    return c;
}

// Sets to value every voxel of the components keep(size, open) selects;
// returns {components, voxels}.
template <class Keep>
std::pair<std::uint64_t, std::uint64_t> set_components(Volume<uint8_t>& b, const Components& c, uint8_t value, Keep keep) {
    std::uint64_t comps = 0, voxels = 0;
    const std::size_t rows = c.row_first.size() - 1;
    for (std::size_t t = 0; t < c.runs.size(); ++t)
        if (c.root[t] == t && keep(c.size[t], c.open[t] != 0)) ++comps, voxels += c.size[t];
    for (std::size_t r = 0; r < rows; ++r)
        for (std::size_t t = c.row_first[r]; t < c.row_first[r + 1]; ++t) {
            const std::uint32_t root = c.root[t];
            if (!keep(c.size[root], c.open[root] != 0)) continue;
            uint8_t* row = b.data() + r * b.nx();
            std::fill(row + c.runs[t].a, row + c.runs[t].b + 1, value);
        }
    return {comps, voxels};
}

std::vector<std::array<int, 3>> ball_offsets(double r) {
    std::vector<std::array<int, 3>> o;
    const int R = static_cast<int>(std::floor(r));
    for (int z = -R; z <= R; ++z)
        for (int y = -R; y <= R; ++y)
            for (int x = -R; x <= R; ++x)
                if (x * x + y * y + z * z <= r * r + 1e-9) o.push_back({x, y, z});
    return o;
}

// Erosion (min) or dilation (max) with a ball; outside the image counts as
// the neutral value (erosion does not eat beads cut by the border). Row by
// row: an output row is the AND (erosion) or OR (dilation) of the input rows
// at the ball's (dy, dz) offsets, each shifted by the offset's dx, with the
// part of a shifted row outside the image left neutral.
Volume<uint8_t> morph(const Volume<uint8_t>& b, const std::vector<std::array<int, 3>>& off, bool erode) {
    Volume<uint8_t> out(b.dims(), b.spacing(), 0);
    const auto nx = static_cast<std::ptrdiff_t>(b.nx()), ny = static_cast<std::ptrdiff_t>(b.ny()),
               nz = static_cast<std::ptrdiff_t>(b.nz());
#pragma omp parallel
    {
        std::vector<uint8_t> acc(static_cast<std::size_t>(nx));
#pragma omp for schedule(static)
        for (std::ptrdiff_t k = 0; k < nz; ++k)
            for (std::ptrdiff_t j = 0; j < ny; ++j) {
                std::fill(acc.begin(), acc.end(), static_cast<uint8_t>(erode));
                for (const auto& o : off) {
                    const std::ptrdiff_t y = j + o[1], z = k + o[2];
                    if (y < 0 || z < 0 || y >= ny || z >= nz) continue;
                    const uint8_t* in = &b(0, static_cast<std::size_t>(y), static_cast<std::size_t>(z));
                    // x + dx inside the image for x in [lo, hi)
                    const std::ptrdiff_t lo = std::max<std::ptrdiff_t>(0, -o[0]), hi = std::min(nx, nx - o[0]);
                    uint8_t* a = acc.data();
                    const uint8_t* src = in + o[0];
                    if (erode) {
                        for (std::ptrdiff_t x = lo; x < hi; ++x) a[x] &= src[x] != 0;
                    } else {
                        for (std::ptrdiff_t x = lo; x < hi; ++x) a[x] |= src[x] != 0;
                    }
                }
                uint8_t* dst = &out(0, static_cast<std::size_t>(j), static_cast<std::size_t>(k));
                for (std::ptrdiff_t x = 0; x < nx; ++x) dst[x] = acc[static_cast<std::size_t>(x)] ? 255 : 0;
            }
    }
    return out;
}

}  // namespace

std::pair<std::uint64_t, std::uint64_t> remove_small_components(Volume<uint8_t>& binary, std::uint64_t min_voxels) {
    const Components c = label_components(binary, true, nullptr);
    return set_components(binary, c, 0, [&](std::uint64_t size, bool) { return size < min_voxels; });
}

std::pair<std::uint64_t, std::uint64_t> fill_enclosed_air(Volume<uint8_t>& binary, std::uint64_t max_voxels,
                                                           const std::vector<uint8_t>* excluded) {
    const Components c = label_components(binary, false, excluded);
    return set_components(binary, c, 255, [&](std::uint64_t size, bool open) { return !open && size <= max_voxels; });
}

std::uint64_t open_binary(Volume<uint8_t>& binary, double r_vox) {
    if (r_vox < 1.0) return 0;
    const auto off = ball_offsets(r_vox);
    Volume<uint8_t> opened = morph(morph(binary, off, true), off, false);
    std::uint64_t removed = 0;
    for (std::size_t p = 0; p < binary.size(); ++p) {
        if (binary.data()[p] && !opened.data()[p]) ++removed;
    }
    binary = std::move(opened);
    return removed;
}

double estimate_bead_radius(const Volume<uint8_t>& b) {
    const Dims d = b.dims();
    const Spacing s = b.spacing();
    double faces = 0;  // area in um^2
    std::uint64_t vox = 0;
    for (std::size_t k = 0; k < d.nz; ++k)
        for (std::size_t j = 0; j < d.ny; ++j)
            for (std::size_t i = 0; i < d.nx; ++i) {
                if (!b(i, j, k)) continue;
                ++vox;
                // Faces towards air inside the image only: the image border cuts beads.
                if (i > 0 && !b(i - 1, j, k)) faces += s.y * s.z;
                if (i + 1 < d.nx && !b(i + 1, j, k)) faces += s.y * s.z;
                if (j > 0 && !b(i, j - 1, k)) faces += s.x * s.z;
                if (j + 1 < d.ny && !b(i, j + 1, k)) faces += s.x * s.z;
                if (k > 0 && !b(i, j, k - 1)) faces += s.x * s.y;
                if (k + 1 < d.nz && !b(i, j, k + 1)) faces += s.x * s.y;
            }
    if (vox == 0 || faces == 0) return 0.0;
    return 3.0 * double(vox) * s.x * s.y * s.z / (faces / 1.5);
}

}  // namespace tomodem
