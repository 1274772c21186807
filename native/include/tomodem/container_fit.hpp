// Container reconstruction from a bead list or from the tomograph's bright wall
// (Tsukahara et al., Phys. Rev. E 77, 061306 (2008), Sec. III C).
//
// Cylinder, eq. (3): minimise sum_i w_i (d(c_i, axis) + r_i - R)^2 over R and the
// axis line, over the beads that touch the wall. The axis is parametrised
// locally (a point moved in the plane normal to the current direction, the
// direction tilted by two small rotations of the current one), and the frame is
// re-centred after every step, so there is no singularity at a vertical (or any)
// axis. Levenberg-Marquardt with an analytic Jacobian; Tukey-biweight IRLS inside
// an iterated choice of the wall-touching beads (fit, keep the beads within a gap
// tolerance of the wall, refit), so false detections outside the wall or deep in
// the packing carry zero weight.
//
// Bottom plane: beads resting on the receptacle bottom satisfy n.c_i - r_i = d;
// the same robust fit over the lowest layer. Hole: beads whose centres lie below
// the bottom plane sit in the hole tube and touch its wall: d(c_i, tube axis) +
// r_i = h, the tube axis running along the bottom normal.
//
// The fit measures the radius the beads see: a DEM-made packing presses its wall
// beads a fraction of a micrometre into the wall, and a segmentation's radius
// bias moves R by the same amount (docs/container.md).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "tomodem/beads.hpp"
#include "tomodem/container.hpp"
#include "tomodem/progress.hpp"

namespace tomodem {

struct CylinderFitOptions {
    // Beads whose gap to the wall |R - d_i - r_i| is within this are taken as
    // touching; <= 0: automatic, clamp(5 sigma, 1% r, 15% r) with sigma the
    // robust residual scale and r the median bead radius.
    double gap_tolerance_um = 0.0;
    int max_selection_rounds = 12;
    // Initial axis direction (need not be exact; any direction works).
    Vec3 initial_dir{0, 0, 1};
    std::optional<Vec3> initial_point_um;  // default: centroid of the beads
    std::optional<double> initial_radius_um;
    // false: plain least squares over the selected beads, no robust weights
    // (what a few lines of SciPy do; kept for comparisons and benchmarks).
    bool robust = true;
};

// A fitted cylinder with its diagnostics.
struct CylinderFit {
    Vec3 axis_point_um{};  // the axis point nearest the centroid of the points used
    Vec3 axis_dir{0, 0, 1};  // unit, pointing to +z
    double radius_um = 0.0;
    double rms_residual_um = 0.0;  // over the points with non-zero weight
    double sigma_um = 0.0;         // robust residual scale
    int n_used = 0;                // points with non-zero weight
    double stderr_radius_um = 0.0;
    double stderr_axis_deg = 0.0;  // rms angle between fitted and true axis
    double stderr_axis_um = 0.0;   // rms offset of the axis point (in the normal plane)
    double largest_empty_arc_deg = 0.0;  // around the axis, among the points used
    double axial_extent_um = 0.0;        // height range of the points used
    bool ill_conditioned = false;
    std::string warning;                 // why, when ill_conditioned
    std::vector<double> residuals_um;    // per input point, d + offset - R
    std::vector<double> weights;         // per input point, 0 = not used
    int iterations = 0;
};

// Generic cylinder fit of points p_i with offsets o_i: d(p_i, axis) + o_i = R.
// Beads: p = centre, o = radius. Wall surface points: o = 0. `scale_um` sets
// the length scale of the tolerances (the median bead radius, or a few voxels).
// Throws InvalidInput when fewer points than 6 are available or touch the wall.
CylinderFit fit_cylinder_points(const std::vector<Vec3>& points, const std::vector<double>& offsets,
                                double scale_um, const CylinderFitOptions& opt = {});

CylinderFit fit_cylinder(const BeadList& beads, const CylinderFitOptions& opt = {});

struct PlaneFit {
    Vec3 point_um{};        // a point on the plane (nearest the centroid of beads used)
    Vec3 normal{0, 0, 1};   // unit, up into the packing
    double rms_residual_um = 0.0;
    double sigma_um = 0.0;
    int n_used = 0;
    double stderr_angle_deg = 0.0;
    double stderr_offset_um = 0.0;
    std::vector<double> residuals_um;  // per bead, n.c - r - d
    std::vector<double> weights;
};

struct HoleFit {
    Vec3 center_um{};      // in the bottom plane
    double radius_um = 0.0;
    double depth_um = 0.0;  // deepest bead bottom below the plane (0: none)
    int n_beads_inside = 0;  // beads whose centre lies below the plane
    int n_used = 0;          // beads that fixed the radius/centre
    double rms_residual_um = 0.0;
    bool fitted = false;     // false: centre = axis meets plane, radius a lower bound or 0
    std::string note;
};

// The bottom plane from the lowest layer of beads: n.c_i - r_i = d. `axis`
// gives the initial normal; beads inside a hole of `hole` are excluded when given.
PlaneFit fit_bottom_plane(const BeadList& beads, const Vec3& initial_normal, double gap_tolerance_um = 0.0,
                          const std::optional<HoleFit>& hole = std::nullopt);

// The hole tube from the beads below the bottom plane (tube axis along the
// normal). With fewer than 4 such beads the centre is where the cylinder axis
// meets the plane and the radius the smallest that holds them (0 with none).
HoleFit fit_hole(const BeadList& beads, const CylinderFit& cylinder, const PlaneFit& plane);

struct ContainerFitOptions {
    CylinderFitOptions cylinder;
    double bottom_gap_tolerance_um = 0.0;  // <= 0: automatic, as for the cylinder
    std::optional<double> hole_radius_um;  // overrides the fitted hole radius
    std::optional<double> hole_depth_um;   // overrides the hole depth
    // An ill-conditioned cylinder (wall beads on one side only, or in one thin
    // layer) is an InvalidInput unless this is set; the result then carries the
    // warning.
    bool accept_ill_conditioned = false;
};

struct ContainerFitResult {
    Container container;  // source "beads", every fitted key filled
    CylinderFit cylinder;
    PlaneFit bottom;
    HoleFit hole;
    std::vector<std::string> warnings;
};

// Cylinder, then bottom plane, hole, and plane again without the hole's beads.
ContainerFitResult fit_container(const BeadList& beads, const ContainerFitOptions& opt = {},
                                 const Progress& progress = {});

// --- estimate from the image -------------------------------------------------

struct WallPointOptions {
    int rays_per_slice = 360;
    std::size_t slice_step = 0;    // 0: automatic, at most ~200 slices
    std::optional<double> threshold;  // default: Otsu on the slices read
    // Axis to cast the rays from (a bead fit); default: the image centre, vertical.
    std::optional<Vec3> axis_point_um, axis_dir;
    // Slices whose centre lies below this height (um, along z) are skipped (the
    // receptacle bottom plate and below); default: none skipped.
    std::optional<double> z_min_um, z_max_um;
    // Minimum bright run (um) that counts as the wall; default 4 voxels.
    std::optional<double> min_wall_thickness_um;
    // Overrides the TIFF's calibration (um per voxel along x, y, z).
    std::optional<std::array<double, 3>> voxel_um;
};

struct WallPoints {
    std::vector<Vec3> points_um;   // inner surface points
    std::vector<std::size_t> slice_of_point;
    double threshold = 0.0;
    std::size_t slices_used = 0, slices_scanned = 0;
    double voxel_um = 1.0;  // mean in-plane voxel size
    double median_radius_um = 0.0;  // of the kept slices' points from the ray origin
};

// Finds the bright wall's inner surface slice by slice: along rays from the axis
// outward, the start (sub-voxel, by linear interpolation of the threshold
// crossing) of the outermost bright run thicker than the wall minimum. Reads the
// tomograph one slice at a time. Slices whose points do not form a circle
// (the bottom plate, slices above the wall) are dropped.
WallPoints find_wall_points(const std::string& tomogram, const WallPointOptions& opt = {},
                            const Progress& progress = {});

// The same cylinder fit to the wall surface points (offsets 0); source "image".
CylinderFit fit_cylinder_to_wall(const WallPoints& wall, const CylinderFitOptions& opt = {});

// Helpers shared with the CLI and tests.
double angle_between_deg(const Vec3& a, const Vec3& b);  // of the lines (0..90)
// Distance between two axis lines measured at the point of line a nearest `at`.
double axis_offset_um(const Vec3& pa, const Vec3& da, const Vec3& pb, const Vec3& db, const Vec3& at);

}  // namespace tomodem
