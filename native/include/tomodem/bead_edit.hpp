// The bead editor's native work, each on one bead's local sub-block only
// (ARCHITECTURE.md, "Memory": full resolution is handled per bead on blocks
// read by slabs, never the whole stack).
//
// 1. split_bead: one under-segmented bead (Tsukahara et al. 2008, Sec. III-B:
//    fused beads the erosion could not separate) into exactly K beads. The
//    block around the bead is preprocessed alone (denoise, one threshold, the
//    clean-up); the glass and air levels come from the list itself (cores of
//    the listed beads, air away from them, darker than glass), since a block
//    is too small to find the bright container wall, which would pull an
//    isodata threshold above the glass; voxels brighter than glass by the
//    contrast (wall, plate) and their blurred rim are no bead's glass, and a
//    given container excludes everything outside it. Each glass voxel
//    belongs to the listed bead nearest in units of radius (the neighbours
//    keep theirs). The exact distance map is flooded by the h-maxima
//    watershed with a decreasing h (from 0.6 x the part radius down) until the
//    regions that are mostly the bead's own voxels number K; where no h gives
//    K, the bead's voxels are cut by K-means (farthest-point seeds,
//    deterministic). Each part's volume-equivalent sphere is then
//    refined against the gray block (refine_beads, the neighbours held at
//    their listed fits). A part smaller than min_part_fraction of an equal
//    share, or an empty region, is an InvalidInput naming the bead.
// 2. merge_over_segmentation: the automatic merge of fit_spheres alone, on a
//    label image; with a bead list whose ids are the labels, only the merged
//    groups change (one bead at the group's volume-equivalent sphere, the
//    smallest id, status "merged"), every other bead is kept as it was.
// 3. refine_one_bead: the sub-voxel refinement of one bead on its block, its
//    neighbours held at their listed fits (the editor's re-fit).
//
//   auto parts = tomodem::split_bead_from_tiff("scan.tif", spacing, beads, 812, 2);
//   tomodem::refine_one_bead_from_tiff("scan.tif", spacing, beads, 5, {});
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>

#include "tomodem/beads.hpp"
#include "tomodem/container.hpp"
#include "tomodem/progress.hpp"
#include "tomodem/spheres.hpp"
#include "tomodem/volume.hpp"
#include "tomodem/watershed.hpp"

namespace tomodem {

// A sub-block of a gray tomograph: gray(i, j, k) is voxel origin + (i, j, k)
// of the whole image, so image coordinates (um) = block coordinates + origin x spacing.
struct GrayBlock {
    Volume<float> gray;
    std::array<std::size_t, 3> origin{};
};

// Reads voxels [lo, hi] (inclusive, clipped to the image) of a TIFF stack, a
// few slices at a time, as float with the given spacing.
GrayBlock read_gray_block(TiffSlabReader& reader, const Spacing& spacing, std::array<std::ptrdiff_t, 3> lo,
                          std::array<std::ptrdiff_t, 3> hi);
// The same box cut from a volume in memory (8-bit, 16-bit or float).
template <class T>
GrayBlock crop_gray_block(const Volume<T>& gray, std::array<std::ptrdiff_t, 3> lo, std::array<std::ptrdiff_t, 3> hi);

struct SplitOptions {
    double block_radii = 2.2;          // block half-size in bead radii (+ 6 voxels)
    double min_part_fraction = 0.2;    // a part below this fraction of volume / K is not a bead
    double assign_max = 1.8;           // glass further than this many radii from the bead is not its
    bool refine = true;                // refine the parts against the gray block
    RefineOptions refine_options;      // container, shell, ... (rounds: passes, neighbours held)
    std::optional<Container> container;  // glass outside it is ignored (the wall)
};

struct SplitReport {
    std::string method;            // "watershed" or "k-means"
    double h_um = 0;               // watershed h that gave K parts (0 for k-means)
    Dims block;                    // size of the block read
    std::size_t refined = 0;       // parts the refinement moved (the others keep the split fit)
};

struct SplitResult {
    BeadList parts;  // K beads, status split: the first keeps the id, the others take max id + 1, ...
    SplitReport report;
};

// Splits bead `id` of `beads` into exactly k beads on a block of the gray
// image. Throws InvalidInput for an unknown id, k < 2, a bead outside the
// image, a region without glass, or parts that are not k plausible beads.
SplitResult split_bead(const GrayBlock& block, const BeadList& beads, std::int64_t id, int k,
                       const SplitOptions& options = {}, const Progress& progress = {});
// Reads the block around the bead from a TIFF stack and splits it.
SplitResult split_bead_from_tiff(const std::string& path, const Spacing& spacing, const BeadList& beads,
                                 std::int64_t id, int k, const SplitOptions& options = {},
                                 const Progress& progress = {});
// The block split_bead needs for bead b (inclusive voxel box, not clipped).
std::pair<std::array<std::ptrdiff_t, 3>, std::array<std::ptrdiff_t, 3>> split_block_box(const Bead& b, const Spacing& s,
                                                                                        const SplitOptions& options);

struct MergeReport {
    std::size_t regions = 0;     // labels in the image
    std::size_t groups = 0;      // merged groups (each of two or more regions)
    std::size_t removed = 0;     // beads (or regions) absorbed by a merge
};

struct MergeResult {
    BeadList beads;
    MergeReport report;
};

// Merges over-segmented regions of a label image (fit_spheres' merge, no
// split). Without beads: the fit of every region (fit_spheres numbering).
// With beads (ids = labels): the list with each merged group replaced.
// labels is rewritten as fit_spheres does (label = bead id of its result).
MergeResult merge_over_segmentation(LabelVolume& labels, const Volume<float>& dist, const BeadList* beads = nullptr,
                                    const SphereFitOptions& options = {}, const Progress& progress = {});

// Refines bead id alone on its block (neighbours held at their listed fits);
// returns the refinement's report (refined = 0 when the fit failed and the
// bead kept its values). Throws InvalidInput for an unknown id or a bead
// outside the image.
RefineReport refine_one_bead(const GrayBlock& block, BeadList& beads, std::int64_t id,
                             const RefineOptions& options = {}, const Progress& progress = {});
RefineReport refine_one_bead_from_tiff(const std::string& path, const Spacing& spacing, BeadList& beads,
                                       std::int64_t id, const RefineOptions& options = {},
                                       const Progress& progress = {});
// The block refine_one_bead needs for bead b.
std::pair<std::array<std::ptrdiff_t, 3>, std::array<std::ptrdiff_t, 3>> refine_block_box(const Bead& b, const Spacing& s,
                                                                                         const RefineOptions& options);

}  // namespace tomodem
