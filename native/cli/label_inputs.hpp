// The inputs fit-spheres and merge-spheres share: a label image with an
// optional voxel-size override, and the distance map that goes with it, read
// from a file when one is given (same size as the labels, their spacing) or
// computed exactly from the labels' foreground.
#pragma once

#include <array>
#include <optional>
#include <string>

#include "tomodem/volume.hpp"
#include "tomodem/watershed.hpp"

namespace tomodem::cli {

// Reads LABELS.tif; a voxel override must be positive in every axis.
LabelVolume read_label_input(const std::string& path, const std::optional<std::array<double, 3>>& voxel_um);

// The distance map for `labels` (read from `distance_path` when set).
Volume<float> distance_for_labels(const LabelVolume& labels, const std::string& labels_path,
                                  const std::optional<std::string>& distance_path);

}  // namespace tomodem::cli
