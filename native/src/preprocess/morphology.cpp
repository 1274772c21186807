// Binary clean-up: opening, small components (splashes), enclosed air
// (bubbles), bead size from volume and surface. See tomodem/preprocess.hpp.
#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "preprocess/components.hpp"
#include "tomodem/preprocess.hpp"

namespace tomodem {

namespace {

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
    const uint8_t* v = binary.data();
    const Components c = label_components(
        binary.dims(), [v](std::size_t p) { return v[p] != 0; }, [](std::size_t) { return false; }, true);
    return set_components(binary.data(), binary.nx(), c, 0, [&](std::uint64_t size, bool) { return size < min_voxels; });
}

std::pair<std::uint64_t, std::uint64_t> fill_enclosed_air(Volume<uint8_t>& binary, std::uint64_t max_voxels,
                                                           const std::vector<uint8_t>* excluded) {
    const uint8_t* v = binary.data();
    const uint8_t* ex = excluded ? excluded->data() : nullptr;
    const Components c = label_components(
        binary.dims(), [v, ex](std::size_t p) { return v[p] == 0 && !(ex && ex[p]); },
        [ex](std::size_t q) { return ex && ex[q]; }, true);
    return set_components(binary.data(), binary.nx(), c, 255,
                          [&](std::uint64_t size, bool open) { return !open && size <= max_voxels; });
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
