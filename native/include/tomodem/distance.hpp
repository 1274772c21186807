// Exact Euclidean distance map of a binary volume.
//
// For every foreground voxel (value != 0) the distance in micrometres from its
// centre to the centre of the nearest background voxel (value 0); background
// voxels get 0. Spacing may differ per axis. Voxels outside the image are
// neither: a volume without background gets +infinity everywhere it is
// foreground (callers that need a finite map check has_background()).
//
// The algorithm is the separable lower envelope of parabolas of Felzenszwalb
// and Huttenlocher, "Distance transforms of sampled functions", Theory of
// Computing 8 (2012) 415 (equivalently Meijster et al. 2000): one pass per
// axis, O(n) in the voxel count, exact (no chamfer approximation such as the
// paper's successive erosions, Tsukahara et al. 2008, Sec. III-B).
// Lines are processed in parallel with OpenMP; each line is computed alone,
// so the result is bit-identical whatever the thread count.
//
//   auto d = tomodem::distance_map(binary);      // Volume<float>, micrometres
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "tomodem/progress.hpp"
#include "tomodem/volume.hpp"

namespace tomodem {

// Distance map in micrometres (see above). Reports progress per axis pass.
Volume<float> distance_map(const Volume<uint8_t>& binary, const Progress& progress = {});

// Squared distances in micrometres^2, the same map before the square root.
Volume<float> squared_distance_map(const Volume<uint8_t>& binary, const Progress& progress = {});

// One line of the lower-envelope transform, exposed for tests:
// out[p] = min_q ((p - q) * step)^2 + f[q]; f[q] = +inf marks "no site".
// work must hold f.size() ints and f.size() + 1 doubles (v, z buffers).
void squared_distance_1d(std::span<const float> f, std::span<float> out, double step,
                         std::vector<int>& v, std::vector<double>& z);

bool has_background(const Volume<uint8_t>& binary);

}  // namespace tomodem
