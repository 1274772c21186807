// From watershed regions to beads: fit, merge, split, flag, refine.
//
// 1. Each region's sphere is the paper's volume-equivalent fit (Tsukahara et
//    al. 2008, Sec. III-B): centroid and r = (3 V / 4 pi)^(1/3); the largest
//    inscribed sphere (the distance map's maximum) and the second moments
//    (aspect = sqrt(largest / smallest eigenvalue)) describe its shape.
// 2. Over-segmentation: adjacent regions whose spheres overlap heavily and
//    whose union is a sphere (aspect near 1, volume within the size
//    distribution) are merged (status "merged").
// 3. Under-segmentation and bad cuts: regions too large for the size
//    distribution or too elongated are re-flooded with a smaller h; a split is
//    kept when every part is a plausible bead (status "split"), otherwise the
//    region is flagged (flag_reason under_segmented, bad_cut, aspherical).
//    Beads cut by the image border are kept and flagged "border".
// 4. Refinement (refine_beads): a sub-voxel fit of centre and radius to the
//    full-resolution gray image. The model of the gray value at x is the sum
//    of blurred balls (non-overlapping glass fractions add under a blur),
//        I(x) = b_out + (b_in - b_out) sum_k P_k(x) + sum_k f_k F_k(x),
//    with P the Gaussian blur (width s) of a ball of radius R at distance rho
//    from its centre, P = Phi(u) - s/(rho sqrt(2 pi)) exp(-u^2/2),
//    u = (R - rho)/s (terms in R + rho dropped), and F = -s^2 lap P =
//    g(u) (s + R u)/rho the transport-of-intensity phase-contrast fringe,
//    bright inside the surface and dark outside, which biases a plain
//    threshold by +0.1..0.2 voxel. Each bead's centre, R, s, f, b_in, b_out are
//    fitted by robust (Huber) Levenberg-Marquardt on the voxels of a shell
//    about its surface, with its neighbours held at their previous fits
//    (contacts are modelled, not cut away) and the voxels near the container
//    wall excluded. The curvature term of P removes the -s^2/R shift of the
//    50 % level of a blurred sphere; s absorbs PSF and partial volume.
//    Per bead, only a local block is touched; refine_beads_from_tiff streams
//    the stack by slabs, so full resolution never needs the whole volume.
//
//   auto fit = tomodem::fit_spheres(ws.labels, dist, {.h_um = h});
//   tomodem::refine_beads(gray, fit.beads, {});
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "tomodem/beads.hpp"
#include "tomodem/container.hpp"
#include "tomodem/progress.hpp"
#include "tomodem/volume.hpp"
#include "tomodem/watershed.hpp"

namespace tomodem {

struct RingProfile;  // tomodem/preprocess.hpp
struct SplashBlob;   // tomodem/preprocess.hpp

struct RegionStats {
    std::uint32_t label = 0;
    std::uint64_t voxels = 0;
    double volume_um3 = 0;
    std::array<double, 3> centroid_um{};
    double r_eq_um = 0;                 // volume-equivalent radius
    double aspect = 1;                  // sqrt(lambda_max / lambda_min) of the second moments
    double max_distance_um = 0;         // largest inscribed sphere radius
    std::array<double, 3> max_distance_at_um{};
    std::array<std::size_t, 3> lo{}, hi{};  // bounding box, inclusive voxel indices
    bool touches_border = false;
};

std::vector<RegionStats> region_statistics(const LabelVolume& labels, const Volume<float>& dist);

struct RegionContact {
    std::uint32_t a = 0, b = 0;  // a < b
    std::uint64_t faces = 0;     // shared voxel faces
};
std::vector<RegionContact> region_contacts(const LabelVolume& labels);

struct SphereFitOptions {
    double h_um = 1.0;                 // h of the watershed that made the labels (splits use h/2, h/4)
    double merge_overlap = 0.6;        // (r1 + r2 - d) / min(r1, r2) above which a merge is tried
    double merge_max_aspect = 1.3;     // the union must be this round
    double under_volume_ratio = 1.8;   // volume / reference volume above which a region holds several beads
    double max_aspect = 1.45;          // more elongated: split or flag
    double small_volume_ratio = 0.3;   // smaller: a fragment
    double drop_volume_ratio = 0.05;   // smaller and alone: a splash, dropped
    double reference_volume_um3 = -1;  // bead volume of the size distribution; < 0: median of round regions
    bool split = true;
};

struct SphereFitReport {
    std::size_t regions = 0, beads = 0, merged = 0, split = 0, flagged = 0, dropped = 0;
    std::size_t trimmed = 0;  // regions cut back to their one inscribed sphere (a neighbour's piece removed)
    std::size_t border = 0, under_segmented = 0, bad_cut = 0, aspherical = 0;
    double reference_volume_um3 = 0, reference_radius_um = 0;
};

struct SphereFitResult {
    BeadList beads;                   // id = 1..n in label order; labels below use the same numbers
    std::vector<RegionStats> regions; // final regions, one per bead
    SphereFitReport report;
};

// Fits, merges, splits and flags; labels is rewritten to the final regions
// (label = bead id, 0 elsewhere), so the stage image shows what was found.
SphereFitResult fit_spheres(LabelVolume& labels, const Volume<float>& dist, const SphereFitOptions& options = {},
                            const Progress& progress = {});

// How far two beads interpenetrate (um; negative: the gap between them),
// the measure drop_overlapping_beads and recover_missed compare with a
// fraction of the smaller radius.
inline double overlap_um(const Bead& a, const Bead& b) {
    return a.radius_um + b.radius_um -
           std::hypot(a.centre_um[0] - b.centre_um[0], a.centre_um[1] - b.centre_um[1], a.centre_um[2] - b.centre_um[2]);
}

// Glass beads do not interpenetrate: of two fits overlapping by more than
// max_overlap x the smaller radius, the flagged one (else the smaller) is a
// fragment or a failed fit and is removed; 2 x max_overlap when the one to
// remove is not flagged (pressed beads fuse over a wide contact).
// Returns the number removed; the order of the others is kept. With
// refined (the list's refinement report), its per-bead levels stay in step.
struct RefineReport;
std::size_t drop_overlapping_beads(BeadList& beads, double max_overlap = 0.25, RefineReport* refined = nullptr);

struct RefineReport;
// Removes the regions that are neither bead-sized nor glass: a radius far
// below the list's own distribution (under median - 4 robust sigma) and an
// edge that is not a glass bead's, since the refinement found none or found
// the inside brighter than glass by more than 0.4 of the glass/void
// contrast (a splash, or blurred bright debris, reads as a small bright
// ball). A small glass bead refines to the glass level and stays. Needs the
// per-bead levels of refine_beads (same order as beads); returns the count.
// With splashes (PreprocessResult::splash_blobs), a fit without a glass
// edge (refinement failed, no phase-contrast fringe: under a quarter of the
// list's median, or an edge blurred over 3 times the list's median) centred
// within half its radius or two sigma of a splash blob goes too: the splash
// itself, in the air between beads, refined as a ball.
std::size_t drop_splashes(BeadList& beads, const RefineReport& refined, double glass_level, double void_level,
                          const std::vector<SplashBlob>* splashes = nullptr);

// Flags as aspherical (status Flagged, reason "aspherical") the `auto` beads
// of at least min_radius_voxels whose refined edge fits a sphere far worse
// than the list's: residual RMS over contrast (from Bead::quality) above
// ratio times the median of the refined beads. A sphere fitted to an
// ellipsoid's edge is not its volume-equivalent sphere (at the paper's size
// the 3 ellipsoids of the 4_5 phantom come out 15-21 um small, 1.6-1.9 times
// the median misfit, every sphere under 1.1); under about 20 voxels noise and
// splashes hide the shape (`medium`: ellipsoids 1.06-1.19, spheres up to
// 1.76), so smaller beads are left as they are. Returns the count.
std::size_t flag_aspherical_fits(BeadList& beads, double voxel_um, double min_radius_voxels = 20.0,
                                 double ratio = 1.3);

// Candidates for beads the detection missed: the glass of the detection
// binary that no bead of the list covers (within its radius plus one voxel
// of the binary), in 6-connected pieces of at least min_fraction of a bead
// of reference_radius_um; one per piece, at its largest inscribed ball (a
// radius within 0.6-1 of the reference), id 0, for the refinement to fit
// (segment's recovery of missed beads); a piece of more than 1.2 beads'
// volume one per ball that peeling it ball by ball leaves of at least half a
// radius. With bright_glass (PreprocessResult::bright_glass, on the binary's
// grid), the pieces of the binary and bright_glass together that hold
// bright glass (beads under a splash, taken with it), instead.
BeadList uncovered_glass_candidates(const Volume<uint8_t>& binary, const BeadList& beads, double reference_radius_um,
                                    double min_fraction = 0.2, const Volume<uint8_t>* bright_glass = nullptr);

struct RefineOptions;
// Fits the candidates of uncovered_glass_candidates as beads, the beads of
// the list held at their refined edges (refined: their refinement's report,
// RefineOptions::held), through refine (refine_beads or
// refine_beads_from_tiff with options); appends the candidates it fitted
// (ids after the largest) and their levels to refined, except those that
// overlap a bead of the list (or an earlier one) by more than max_overlap x
// the smaller radius (drop_overlapping_beads' measure). An oversized fit of
// the list (radius over its median plus 4 robust sigma: several beads fitted
// as one) that a candidate overlaps goes instead, and the glass it covered
// is searched once more; replaced (when given) gets how many went. Returns
// how many candidates were added.
std::size_t recover_missed(BeadList& beads, RefineReport& refined, const Volume<uint8_t>& binary,
                           double reference_radius_um, double max_overlap, const RefineOptions& options,
                           const std::function<RefineReport(BeadList&, const RefineOptions&)>& refine,
                           const Volume<uint8_t>* bright_glass = nullptr, std::size_t* replaced = nullptr);

struct RefineOptions {
    double shell_um = -1;          // half-width of the first shell; < 0: 3 voxels + 1.5 x detection voxel
    double detection_voxel_um = 0; // voxel size the beads were detected at (sets the first shell)
    double initial_sigma_um = -1;  // < 0: one voxel
    std::size_t max_samples = 40000;  // per bead, deterministic subsample of the shell
    int rounds = 3;                // passes over all beads (neighbours from the previous pass)
    bool fringe = true;            // fit the phase-contrast fringe term
    std::optional<Container> container;  // voxels beyond radius - margin are not used
    double wall_margin_um = -1;    // < 0: twice the larger of the voxel and the measured blur
    // The container's bottom plane and hole are known (a container file):
    // voxels within the margin above the plate, or of the hole tube's wall,
    // are not used either. With fit_plate instead (a container found in the
    // image, which gives the wall alone), they are fitted to the first
    // round's beads as fit_container does, and left out from the second on.
    bool plate_known = false;
    bool fit_plate = false;
    // Voxels not to fit (PreprocessResult::splash_mask), at any scale: a
    // sample at x um is left out when (*excluded)(floor(x / spacing)) != 0.
    const Volume<uint8_t>* excluded = nullptr;
    // The excluded voxels' splashes as blobs (PreprocessResult::splash_blobs,
    // in um): a bead whose edge shell they would cover is fitted beside them,
    // each blob's centre, amplitude and width fitted too, instead of losing
    // the covered samples. Null or empty: the mask alone.
    const std::vector<SplashBlob>* splashes = nullptr;
    // Ring artifacts to take out of the gray values before fitting (preprocess's
    // RingProfile, measured at any scale); null: none.
    const RingProfile* rings = nullptr;
    // The detection-scale gray image (block means of the same tomograph, the
    // same micrometre frame); when set, a first round fits every bead there
    // and the full-resolution rounds start from those fits (coarse to fine).
    const Volume<float>* coarse = nullptr;
    int threads = 0;               // 0: OpenMP default
    double slab_memory_mb = 1024;  // refine_beads_from_tiff: memory for the slab window
    // With held: the beads before index held->interior_level.size() are
    // held at their values, their edges (levels, blur, fringe) those of this
    // earlier report, as the neighbours of the beads after them, which alone
    // are refined (segment's recovery of missed beads). Held beads are left
    // out of the returned counts and levels (NaN).
    const RefineReport* held = nullptr;
};

struct RefineReport {
    std::size_t refined = 0, failed = 0;
    bool plate_cut = false;  // the plate's and the hole tube's margins were left out (RefineOptions::plate_known, fit_plate)
    std::optional<Container> container;  // the container cut at: the options', its plate fitted with fit_plate
    double mean_shift_um = 0, mean_dr_um = 0;  // last round, refined beads
    double mean_sigma_um = 0, mean_fringe = 0, mean_contrast = 0;
    std::size_t slabs_read = 0;  // refine_beads_from_tiff: reads from the file (one slice each)
    std::size_t coarse_kept = 0;  // beads whose full-resolution rounds started from the coarse fit
    std::size_t beside_splashes = 0;  // beads whose last fit took splash blobs out of their edge (RefineOptions::splashes)
    // Per bead, in list order: the fitted gray levels inside and outside its
    // edge (b_in, b_out of the model); NaN where the fit failed.
    std::vector<double> interior_level, exterior_level;
    // ... and its blur sigma (um) and fringe amplitude f (gray): with the
    // levels, the edge a later refinement holds it at (RefineOptions::held).
    std::vector<double> blur_um, fringe_gray;
};

// Refines beads in place (centre, radius, quality = 1 / (1 + rms residual / contrast)).
// A bead whose fit fails or runs off keeps its detection values and counts as failed.
template <class T>
RefineReport refine_beads(const Volume<T>& gray, BeadList& beads, const RefineOptions& options = {},
                          const Progress& progress = {});

// Same on a TIFF stack read by slabs (TiffSlabReader); spacing overrides the
// file's calibration.
RefineReport refine_beads_from_tiff(const std::string& path, const Spacing& spacing, BeadList& beads,
                                    const RefineOptions& options = {}, const Progress& progress = {});
// ... through a reader already open (segment refines three times, and each
// opening of `medium`'s 291 pages took 6 ms).
RefineReport refine_beads_from_tiff(TiffSlabReader& reader, const Spacing& spacing, BeadList& beads,
                                    const RefineOptions& options = {}, const Progress& progress = {});

// A bead's edge as the refinement fitted it (RefineReport's per-bead levels).
struct EdgeLevels {
    double interior = 0, exterior = 0;  // gray inside and outside the edge
    double blur_um = 0;                 // blur sigma
};

// The glass of one bead on a gray block (aspherical_volume.cpp says why):
// block voxel (i, j, k) is image voxel origin + (i, j, k), the image frame
// in um as the beads'. The glass fraction (v - exterior) / (interior -
// exterior) of each voxel, the neighbours' blurred glass taken out, summed
// first over the ball of reach_um about the bead's centre at the levels of
// `edge`, which gives the bead's shape from its second moments; then the
// bead's own levels within half its semi-axes and in the air about it; then
// the sum over that ellipsoid widened by four blur widths and a voxel at
// those levels: the volume, centroid and volume-equivalent radius. Voxels
// at (x, y, z) um where cut(x, y, z) (the container's glass) are left out;
// volume_um3 = 0 when there is no glass or no shape to measure, or when the
// widened ellipsoid reaches the cut.
struct GlassVolume {
    double volume_um3 = 0, radius_um = 0;
    std::array<double, 3> centroid_um{};
    std::array<double, 3> semi_axes_um{};  // of the ellipsoid with the same second moments, ascending
    std::size_t voxels = 0;                // in the widened ellipsoid
    double interior = 0, exterior = 0;     // the bead's own levels, measured (gray)
    std::size_t cut = 0;                   // voxels within the reach left out by the cut
};
GlassVolume glass_volume(const Volume<float>& block, const std::array<std::size_t, 3>& origin, const Bead& bead,
                         const EdgeLevels& edge, double reach_um, const BeadList& neighbours,
                         const std::vector<EdgeLevels>& neighbour_edges,
                         const std::function<bool(double, double, double)>& cut = {});

// The model profile P(rho) of a blurred ball, exposed for tests.
double blurred_ball(double rho, double radius, double sigma);

}  // namespace tomodem
