// Bead lists rendered on a tomograph's voxel grid, and the symmetric
// differences the paper uses to judge fits and simulations (Tsukahara et al.
// 2008, Figs. 9-11, 14, 15):
//  - render_beads: a label stack (voxel = bead id where its centre lies in the
//    sphere) or a binary stack (255 inside any sphere);
//  - sphere_discrepancy: spheres against the preprocessed binary image (Fig. 9):
//    per bead the voxels of the sphere that are void in the image (missing) and
//    the glass voxels in a shell around it that no sphere covers (extra); the
//    discrepancy volume dV gives the error estimates of eqs. (1)-(2) as we read
//    them: a radius error dr leaves dV = 4 pi r^2 dr, a centre offset d leaves
//    dV = 2 pi r^2 d (first order), so dr_est = dV / (4 pi r^2) and
//    dx_est = dV / (2 pi r^2);
//  - beads_difference: two bead lists (simulation and experiment) as an 8-bit
//    stack, 0 where they agree, 128 only in the first, 255 only in the second
//    (Figs. 14, 15), plus its vertical cut through the axis.
// Everything streams by z-slab: the label image of a 5 GB tomograph is never
// held whole.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "tomodem/beads.hpp"
#include "tomodem/progress.hpp"
#include "tomodem/volume.hpp"

namespace tomodem {

struct RenderGrid {
    Dims dims;
    Spacing spacing;
};

// The grid of an existing stack (its dimensions and calibration).
RenderGrid grid_of_tiff(const std::string& path);

// Labels of slices [k0, k0 + count): 0 outside every sphere, else the index+1
// of the bead (in list order) whose centre is nearest among those containing
// the voxel centre.
void render_label_slab(const BeadList& beads, const RenderGrid& grid, std::size_t k0, std::size_t count,
                       std::vector<std::uint32_t>& out);

enum class RenderKind { Labels, Binary };

// Writes the rendering as a calibrated stack: labels are bead ids, 16-bit
// while the largest id fits, else 32-bit float (exact to 2^24, refused above);
// binary is 8-bit 0/255.
void render_beads(const BeadList& beads, const RenderGrid& grid, RenderKind kind, const std::string& out_path,
                  const Progress& progress = {});

struct BeadDiscrepancy {
    std::int64_t id = 0;
    double radius_um = 0.0;
    std::uint64_t sphere_voxels = 0, missing_voxels = 0, extra_voxels = 0;
    double discrepancy_um3 = 0.0;  // (missing + extra) voxel volumes
    double dr_est_um = 0.0, dx_est_um = 0.0;
};

struct DiscrepancyResult {
    std::vector<BeadDiscrepancy> beads;       // list order
    double mean_discrepancy_um3 = 0.0;         // per bead
    double mean_relative_discrepancy = 0.0;    // dV / sphere volume, mean over beads
    double mean_dr_est_um = 0.0, mean_dx_est_um = 0.0;
};

// Spheres against a binary stack (nonzero = glass) on the same grid; shell is
// the width around each sphere where uncovered glass counts as its extra
// (default: 3 voxels). diff_path, if not empty, receives the 8-bit difference
// stack (128 sphere only, 255 image only).
DiscrepancyResult sphere_discrepancy(const BeadList& beads, const std::string& binary_path, const std::string& diff_path,
                                     double shell_um = -1.0, const Progress& progress = {});

struct DifferenceResult {
    std::uint64_t only_first_voxels = 0, only_second_voxels = 0, both_voxels = 0;
    double difference_volume_um3 = 0.0;
};

// Two bead lists rendered on one grid; writes the 8-bit difference stack and,
// if cut_png is not empty, a PNG of the vertical xz cut at y = cut_y_um
// (grey: both, red: only the first, blue: only the second).
DifferenceResult beads_difference(const BeadList& first, const BeadList& second, const RenderGrid& grid,
                                  const std::string& diff_path, const std::string& cut_png, double cut_y_um,
                                  const Progress& progress = {});

}  // namespace tomodem
