// Binary clean-up: opening, small components (splashes), enclosed air
// (bubbles), bead size from volume and surface. See tomodem/preprocess.hpp.
#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "tomodem/preprocess.hpp"

namespace tomodem {

namespace {

// 6-connected components of voxels with (binary != 0) == fg; visit(component)
// is called with the component's voxel indices and whether it touches the
// image border or an excluded voxel.
template <class Visit>
void for_each_component(const Volume<uint8_t>& b, bool fg, const std::vector<uint8_t>* excluded, Visit visit) {
    const Dims d = b.dims();
    const std::size_t n = d.count();
    std::vector<uint8_t> seen(n, 0);
    std::vector<std::size_t> comp, stack;
    const uint8_t* v = b.data();
    for (std::size_t s = 0; s < n; ++s) {
        if (seen[s] || (v[s] != 0) != fg || (excluded && (*excluded)[s])) continue;
        comp.clear();
        stack.assign(1, s);
        seen[s] = 1;
        bool open = false;
        while (!stack.empty()) {
            const std::size_t p = stack.back();
            stack.pop_back();
            comp.push_back(p);
            const std::size_t i = p % d.nx, j = (p / d.nx) % d.ny, k = p / d.slice();
            if (i == 0 || j == 0 || k == 0 || i + 1 == d.nx || j + 1 == d.ny || k + 1 == d.nz) open = true;
            const std::array<std::pair<bool, std::ptrdiff_t>, 6> nb{{
                {i > 0, -1}, {i + 1 < d.nx, 1},
                {j > 0, -static_cast<std::ptrdiff_t>(d.nx)}, {j + 1 < d.ny, static_cast<std::ptrdiff_t>(d.nx)},
                {k > 0, -static_cast<std::ptrdiff_t>(d.slice())}, {k + 1 < d.nz, static_cast<std::ptrdiff_t>(d.slice())}}};
            for (const auto& [ok, off] : nb) {
                if (!ok) continue;
                const std::size_t q = p + off;
                if (excluded && (*excluded)[q]) {
                    open = true;
                    continue;
                }
                if (seen[q] || (v[q] != 0) != fg) continue;
                seen[q] = 1;
                stack.push_back(q);
            }
        }
        visit(comp, open);
    }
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
// the neutral value (erosion does not eat beads cut by the border).
Volume<uint8_t> morph(const Volume<uint8_t>& b, const std::vector<std::array<int, 3>>& off, bool erode) {
    Volume<uint8_t> out(b.dims(), b.spacing(), 0);
    const auto nx = static_cast<std::ptrdiff_t>(b.nx()), ny = static_cast<std::ptrdiff_t>(b.ny()),
               nz = static_cast<std::ptrdiff_t>(b.nz());
#pragma omp parallel for schedule(static)
    for (std::ptrdiff_t k = 0; k < nz; ++k)
        for (std::ptrdiff_t j = 0; j < ny; ++j)
            for (std::ptrdiff_t i = 0; i < nx; ++i) {
                bool r = erode;
                for (const auto& o : off) {
                    const std::ptrdiff_t x = i + o[0], y = j + o[1], z = k + o[2];
                    if (x < 0 || y < 0 || z < 0 || x >= nx || y >= ny || z >= nz) continue;
                    const bool on = b(x, y, z) != 0;
                    if (erode && !on) { r = false; break; }
                    if (!erode && on) { r = true; break; }
                }
                out(i, j, k) = r ? 255 : 0;
            }
    return out;
}

}  // namespace

std::pair<std::uint64_t, std::uint64_t> remove_small_components(Volume<uint8_t>& binary, std::uint64_t min_voxels) {
    std::uint64_t comps = 0, voxels = 0;
    std::vector<std::size_t> kill;
    for_each_component(binary, true, nullptr, [&](const std::vector<std::size_t>& c, bool) {
        if (c.size() >= min_voxels) return;
        ++comps;
        voxels += c.size();
        kill.insert(kill.end(), c.begin(), c.end());
    });
    for (std::size_t p : kill) binary.data()[p] = 0;
    return {comps, voxels};
}

std::pair<std::uint64_t, std::uint64_t> fill_enclosed_air(Volume<uint8_t>& binary, std::uint64_t max_voxels,
                                                           const std::vector<uint8_t>* excluded) {
    std::uint64_t comps = 0, voxels = 0;
    std::vector<std::size_t> fill;
    for_each_component(binary, false, excluded, [&](const std::vector<std::size_t>& c, bool open) {
        if (open || c.size() > max_voxels) return;
        ++comps;
        voxels += c.size();
        fill.insert(fill.end(), c.begin(), c.end());
    });
    for (std::size_t p : fill) binary.data()[p] = 255;
    return {comps, voxels};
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
