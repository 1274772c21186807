// 3D watershed of a distance map: one label per bead.
//
// Flooding by immersion (Vincent and Soille 1991; Meyer 1994) from the top of
// the distance map down, with a bucket queue on the distance quantised to
// `quantum_um`: every foreground voxel joins the basin of an already flooded
// neighbour, a voxel with none opens a new basin. Where two basins meet at
// level L, the one whose peak rises less than `h_um` above L is merged into
// the other: this is the marker watershed from the h-maxima of the distance map
// (markers = regional maxima of dynamic >= h), so plateaus (dynamic 0) and
// shallow necks between two halves of one bead never split it, while two beads
// in contact, whose neck is at least h below both peaks, stay apart.
// This replaces the paper's successive erosions (Tsukahara et al. 2008,
// Sec. III-B) and their chamfer error.
//
// Labels are 32-bit (no 65,535 or 2^23 cap), 0 = background, 1..count in the
// raster order of each region's first voxel. Voxels of one level are flooded in
// raster order and ties between basins go to the higher peak, then the older
// basin: the result is deterministic and does not depend on the thread count.
//
//   auto d = tomodem::distance_map(binary);
//   auto ws = tomodem::watershed(d, {.h_um = 0.3 * radius_um});
#pragma once

#include <cstdint>

#include "tomodem/progress.hpp"
#include "tomodem/volume.hpp"

namespace tomodem {

using LabelVolume = Volume<std::uint32_t>;

struct WatershedOptions {
    double h_um = 1.0;        // minimal dynamic of a marker (depth of a neck that separates)
    double quantum_um = 0.0;  // bucket width; <= 0: a tenth of the smallest voxel size
    bool connectivity26 = false;  // 6-connected flooding by default
};

struct WatershedResult {
    LabelVolume labels;
    std::uint32_t count = 0;      // number of regions
    std::uint64_t basins_opened = 0;  // regional maxima met (before h merging)
};

// dist: distance map in micrometres (> 0 on foreground, 0 on background).
// Throws InvalidInput for a non-finite distance (a binary without background),
// a negative h or more voxels than 32-bit indices hold.
WatershedResult watershed(const Volume<float>& dist, const WatershedOptions& options = {},
                          const Progress& progress = {});

}  // namespace tomodem
