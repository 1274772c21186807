// The whole detection chain in one call: tomogram -> bead list.
//
//   read (by slabs, block-averaged by --downsample K) -> preprocess ->
//   distance map -> watershed -> fit / merge / split / flag ->
//   refine every bead at full resolution (slab window, or in memory when K=1).
//
// Beyond the voxel size nothing is required: bead size, noise, thresholds,
// denoising width and the container wall are estimated from the image, each
// estimate can be overridden, and all go to the report with the counts,
// timings and peak memory of every stage (CONTRACT.md, `segment`).
//
//   tomodem::SegmentOptions o;                     // voxel size from the TIFF
//   auto r = tomodem::segment_file("tomogram.tif", o);
//   tomodem::write_beads_csv("beads.csv", r.beads);
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tomodem/beads.hpp"
#include "tomodem/preprocess.hpp"
#include "tomodem/progress.hpp"
#include "tomodem/spheres.hpp"
#include "tomodem/volume.hpp"
#include "tomodem/watershed.hpp"

namespace tomodem {

struct SegmentOptions {
    std::optional<std::array<double, 3>> voxel_um;  // overrides the TIFF calibration
    int downsample = 0;            // detection scale K; 0: auto (1 while the volume is small)
    double auto_max_voxels = 100e6;  // auto: the smallest K whose detection grid has at most this many voxels
    int threads = 0;               // 0: OpenMP default
    bool refine = true;            // sub-voxel refinement at full resolution
    // Detected at 1/K (K > 1), the refinement first fits every bead on the
    // detection-scale image (RefineOptions::coarse): 1 always, 0 never, -1
    // when the bead radius there is below min_detection_radius_vox (there the
    // detection starts the fits poorly; above, the round costs more than it saves).
    int coarse_start = -1;
    bool ring_correction = true;   // ring artifacts measured (detection scale) and taken out of the gray values the refinement fits
    double h_um = -1;              // watershed h; < 0: from the bead radius
    double h_fraction = 0.1;       // h = h_fraction x estimated bead radius (measured best on the phantoms)
    PreprocessOptions preprocess;  // every preprocessing estimate can be overridden here
    SphereFitOptions fit;          // merge / split / flag thresholds (h_um is set from above)
    RefineOptions refine_options;
    bool keep_stages = false;      // return binary, distance and label images
    // Below this bead radius (voxels at the detection scale) detection loses
    // beads: the automatic downsample goes finer while memory allows, and a
    // radius still below it is reported in SegmentReport::warnings.
    double min_detection_radius_vox = 8.0;
    // Final fits overlapping by more than this x the smaller radius: the
    // smaller is a fragment and is dropped (drop_overlapping_beads).
    double max_overlap = 0.25;
    // After the refinement, the binary's glass that no bead covers, in
    // pieces of at least a fifth of a bead, is fitted as beads the detection
    // missed (with the refined beads held as neighbours: recover_missed).
    bool recover_missed = true;
};

struct StageRecord {
    std::string name;
    double wall_s = 0;
    double peak_rss_mb = 0;  // process high-water mark at the end of the stage
};

struct SegmentReport {
    std::string input;
    Dims dims;                 // full resolution
    Spacing spacing;           // full resolution, um
    std::string spacing_source;  // "tiff" or "option"
    int downsample = 1;
    Dims detection_dims;
    PreprocessReport preprocess;
    double h_um = 0;
    bool h_overridden = false;
    std::uint32_t watershed_regions = 0;
    std::uint64_t watershed_maxima = 0;
    SphereFitReport fit;
    bool refined = false;
    RefineReport refine;
    std::size_t beads = 0;
    std::size_t overlap_dropped = 0;  // fragments removed after the fit (drop_overlapping_beads)
    std::size_t splashes_dropped = 0; // small regions that are not glass, removed after refinement (drop_splashes)
    std::size_t plate_dropped = 0;    // fits centred in the bottom plate's body outside the hole (pieces of the plate)
    std::size_t recovered = 0;        // beads found in glass no detected bead covered (SegmentOptions::recover_missed)
    std::size_t replaced_oversized = 0;  // oversized fits (several beads as one) that recovered beads replaced
    double ring_max_gray = 0;         // largest ring offset taken out before the refinement (0: none)
    std::size_t aspherical_fits = 0;  // beads flagged aspherical by their refined fit (flag_aspherical_fits)
    std::size_t aspherical_sized = 0; // of those, sized by the volume and centroid of their glass (glass_volume)
    std::vector<StageRecord> stages;
    double wall_s = 0, peak_rss_mb = 0;
    double detection_radius_vox = 0;  // estimated bead radius in voxels at the detection scale
    std::vector<std::string> notes;
    std::vector<std::string> warnings;  // results likely degraded (e.g. beads too small at the detection scale)
};

struct SegmentResult {
    BeadList beads;
    SegmentReport report;
    // With keep_stages, at the detection scale:
    Volume<uint8_t> binary;
    Volume<float> distance;
    LabelVolume labels;
    Volume<uint8_t> splash_mask;  // 1 where the refinement left splash voxels out (empty: none)
};

// From a TIFF stack (or a folder of single-slice TIFFs). Throws InvalidInput
// when neither the calibration nor options.voxel_um gives the voxel size, for
// fewer than 3 slices, rows or columns, or an all-glass binary.
SegmentResult segment_file(const std::string& path, const SegmentOptions& options = {},
                           const Progress& progress = {});

// No bead lies in the bottom plate's body outside its hole (PreprocessReport::
// plate_slice_begin, plate_slice_end, plate_hole_radius_um, on the detection
// grid of spacing det): drops the beads centred there, a slice in from
// either end of the body (segment does so after the refinement). Returns
// how many.
std::size_t drop_beads_in_plate(BeadList& beads, const PreprocessReport& pre, const Spacing& det);

// From a volume in memory (its spacing is used unless options.voxel_um is set).
template <class T>
SegmentResult segment_volume(const Volume<T>& gray, const SegmentOptions& options = {},
                             const Progress& progress = {});

nlohmann::json to_json(const PreprocessReport& r);
nlohmann::json to_json(const SphereFitReport& r);
nlohmann::json to_json(const RefineReport& r);
nlohmann::json to_json(const SegmentReport& r);

// Stage images of the contract: labels as 16-bit while they fit, else 32-bit
// float (exact up to 2^24; more labels throw ResourceLimit).
void write_labels_tiff(const std::string& path, const LabelVolume& labels);
// Reads a label image written as 8/16-bit or float (non-integral or negative
// values throw InvalidInput naming the file).
LabelVolume read_labels_tiff(const std::string& path);
// Writes DIR/binary.tif, DIR/distance.tif, DIR/labels.tif of a kept result.
void write_segment_stages(const std::string& dir, const SegmentResult& r);

// Process peak resident memory (VmHWM) in MB; 0 where /proc is missing.
double peak_rss_mb();

}  // namespace tomodem
