// Preprocessing of a gray tomograph into a binary glass (255) / air (0) image.
//
// The paper's images have a contrast-to-noise ratio of 0.56 dB (void 145,
// glass 160, noise sigma about 14 gray), intensity drift along z, a bright
// container wall, ring artifacts, splashes and air bubbles inside beads
// (Tsukahara et al. 2008, Sec. III-A). The chain here:
//   1. denoise (Gaussian by default: on such noise it gave the lowest voxel
//      misclassification of Gaussian, median and bilateral, docs/detection.md);
//      its width comes from the measured noise and contrast;
//   2. find the container wall (the bright ring of the z-averaged image) and
//      exclude it and everything outside it;
//   3. threshold each z-layer at the midpoint of its own void and glass levels
//      (isodata), interpolated between layers: the paper's answer to z drift;
//   4. morphological opening (removes thin ring remnants and spikes), removal
//      of small components (splashes), filling of enclosed air (bubbles).
// Every estimate can be overridden by an option and is returned in the report.
//
//   auto gray = tomodem::read_tiff_as<float>("tomogram.tif");
//   auto pre = tomodem::preprocess(gray, {});
//   tomodem::write_tiff("binary.tif", pre.binary);
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "tomodem/container.hpp"
#include "tomodem/progress.hpp"
#include "tomodem/volume.hpp"

namespace tomodem {

enum class DenoiseMethod { Gaussian, Median, Bilateral, None };
std::string to_string(DenoiseMethod m);
// "gaussian", "median", "bilateral", "none"; throws InvalidInput naming the value.
DenoiseMethod parse_denoise_method(const std::string& s);

// Separable Gaussian of standard deviation sigma_um (per-axis in voxels from the
// spacing), borders replicated. OpenMP over lines, deterministic.
Volume<float> gaussian_filter(const Volume<float>& v, double sigma_um);
// Median over the (2r+1)^3 cube, borders replicated.
Volume<float> median_filter(const Volume<float>& v, int radius_vox = 1);
// Bilateral filter: spatial Gaussian sigma_um, range Gaussian sigma_range (gray).
Volume<float> bilateral_filter(const Volume<float>& v, double sigma_um, double sigma_range);
Volume<float> denoise(const Volume<float>& v, DenoiseMethod m, double sigma_um, double noise_sigma);

// Mean of K x K x K blocks (the last partial block of each axis averages what
// is there); spacing multiplied by K. K = 1 converts to float.
template <class T>
Volume<float> downsample_mean(const Volume<T>& v, int k);

// Noise standard deviation from the median absolute difference of x-neighbours
// (robust to edges, which are few): 1.4826 * MAD / sqrt(2).
double estimate_noise_sigma(const Volume<float>& v);

// Two phases from a sample of gray values by isodata (Ridler-Calvard):
// the threshold is the midpoint of the two class means, which puts the
// surface at the 50% partial-volume level.
struct TwoPhaseLevels {
    double void_level = 0, glass_level = 0, threshold = 0;
    double void_sd = 0, glass_sd = 0;
    double glass_fraction = 0;
    // (glass - void) / pooled SD.
    double separation = 0;
    bool bimodal = false;  // set by preprocess: contrast > 3.5 x the noise left by the denoiser
};
TwoPhaseLevels isodata_levels(std::span<const float> values);

// The container wall as the image shows it: a bright ring whose centre may
// drift linearly with the slice (tilted axis), in voxel coordinates.
struct WallEstimate {
    bool found = false;
    double cx0 = 0, cy0 = 0;        // ring centre at slice 0 (voxel units, pixel edges on integers)
    double dcx_dk = 0, dcy_dk = 0;  // drift per slice
    double inner_radius_vox = 0;    // inner surface
    double wall_level = 0;          // gray level of the wall
    double rms_vox = 0;             // circle fit residual
    double cx(double k) const { return cx0 + dcx_dk * k; }
    double cy(double k) const { return cy0 + dcy_dk * k; }
};
// Finds the wall from z-averaged chunks of a denoised volume; found = false
// when no ring brighter than its inside exists (a cropped or synthetic image).
WallEstimate detect_wall(const Volume<float>& smoothed);
// The same wall as a Container (micrometres), for fit-container and reports.
Container wall_to_container(const WallEstimate& w, const Spacing& s, std::size_t nz);

struct PreprocessOptions {
    DenoiseMethod denoise = DenoiseMethod::Gaussian;
    double sigma_um = -1;              // denoising width; < 0: from noise and contrast (block_mean 1)
                                       // or from the block size (block_mean > 1, below)
    // The image is a block_mean^3 mean of the scan (segment --downsample K):
    // the block already smooths, and the automatic width tops it up to one
    // scan voxel (see preprocess.cpp) instead of the noise rule's width.
    int block_mean = 1;
    double noise_sigma = -1;           // < 0: estimated
    double threshold = std::numeric_limits<double>::quiet_NaN();  // one gray threshold for all slices
    double layer_um = -1;              // z-layer of the adaptive threshold; < 0: auto; 0: one global threshold
    double bead_radius_um = -1;        // < 0: estimated from the binary (3 V / S)
    double min_object_fraction = 0.15; // components under this fraction of a bead's volume are splashes
    int open_radius_vox = 1;           // opening radius (0: none)
    bool fill_bubbles = true;
    bool exclude_wall = true;          // detect and exclude the wall
    std::optional<Container> container;  // known container: exclude outside it (skips detection)
    double wall_margin_um = -1;        // also excluded inside the wall; < 0: 2 sigma + 1 voxel
    bool splash_mask = true;           // mask the voxels splashes brighten (PreprocessResult::splash_mask)
    bool measure_rings = false;        // measure the ring artifacts (PreprocessResult::rings)
    bool keep_bright_glass = false;    // keep the glass the bright exclusion took (PreprocessResult::bright_glass)
};

struct PreprocessReport {
    double noise_sigma = 0;
    DenoiseMethod denoise = DenoiseMethod::Gaussian;
    double sigma_um = 0;
    TwoPhaseLevels levels;                // global, inside the container
    double layer_um = 0;                  // 0: global threshold
    std::vector<double> threshold_per_slice;
    bool threshold_overridden = false;
    WallEstimate wall;
    bool container_given = false;
    double wall_margin_um = 0;
    double bright_level = 0;              // plate / tube / splash exclusion level (0: none)
    // The bottom plate's body, where no bead lies outside the hole: its
    // slices [plate_slice_begin, plate_slice_end) of the detection grid (an
    // empty range: none found) and the hole's radius about the wall's axis.
    std::size_t plate_slice_begin = 0, plate_slice_end = 0;
    double plate_hole_radius_um = 0;
    double residual_noise = 0;            // noise sd left by the denoiser
    double bead_radius_um = 0;
    bool bead_radius_overridden = false;
    std::uint64_t opened_voxels = 0;      // foreground removed by the opening
    std::uint64_t splashes_removed = 0, splash_voxels = 0;
    double splash_mask_level = 0;         // smoothed gray a splash's core exceeds (0: no mask)
    std::uint64_t splashes_masked = 0, splash_mask_voxels = 0;
    std::uint64_t bubbles_filled = 0, bubble_voxels = 0;
    std::uint64_t inside_voxels = 0, glass_voxels = 0;
    std::vector<std::string> notes;       // e.g. "one phase only: no beads"
};

// Ring artifacts as a gray offset per slice and radial bin about the image
// centre (the reconstruction's rotation axis); rings.cpp says how.
struct RingProfile {
    double centre_x_um = 0, centre_y_um = 0, bin_um = 0;
    double slice_um = 0;        // slice thickness of the image measured (any scale may use the profile)
    std::size_t bins = 0, nz = 0;
    std::vector<float> offset;  // nz x bins, gray; empty: none measured
    double max_abs() const {
        double m = 0;
        for (float v : offset) m = std::max(m, double(std::abs(v)));
        return m;
    }
};

// One splash of the mask, as the Gaussian blob it is taken for: it adds
// amplitude_gray exp(-|x - centre|^2 / (2 sigma^2)) to the scan (the scan's
// own blob, the smoothing it was measured through taken off). A start for
// the refinement, which fits it beside a bead its mask would cover.
struct SplashBlob {
    Vec3 centre_um{};
    double amplitude_gray = 0, sigma_um = 0;
};

struct PreprocessResult {
    Volume<uint8_t> binary;   // 255 glass, 0 air or excluded
    Volume<uint8_t> splash_mask;  // 1 where a splash adds more than about 2 gray; empty when off
    // 255 where the threshold found glass that the bright exclusion took out
    // of the inside above the bottom plate's body (splashes joined to the
    // wall or the plate by the exclusion's growth, with the beads under them;
    // the wall's fringe), with keep_bright_glass; empty when none. The
    // recovery of missed beads looks there for beads under a splash.
    Volume<uint8_t> bright_glass;
    std::vector<SplashBlob> splash_blobs;  // the mask's splashes as blobs (with splash_mask)
    RingProfile rings;            // with measure_rings
    PreprocessReport report;
};

// A RingProfile on one voxel grid (any scale): each column's radial bin and
// weight computed once, so taking the rings out costs a lookup per voxel.
class RingLookup {
public:
    RingLookup() = default;
    RingLookup(const RingProfile& rings, const Dims& dims, const Spacing& spacing);
    bool empty() const { return rings_ == nullptr; }
    // Offset (gray) at voxel (i, j, k) of the grid.
    float at(std::size_t i, std::size_t j, std::size_t k) const {
        const float* off = row(k);
        return off ? offset(off, j * nx_ + i) : 0.0f;
    }
    // Subtracts the offsets from slice k (nx x ny values).
    void subtract(float* slice, std::size_t k) const;

private:
    // The one interpolation of slice row off at column c: at() and subtract()
    // share it, so a voxel corrected on its own (the streaming refinement)
    // is the same float as one corrected with its slice.
    float offset(const float* off, std::size_t c) const { return off[bin_[c]] + frac_[c] * (off[bin_[c] + 1] - off[bin_[c]]); }
    const float* row(std::size_t k) const {
        return k < slice_row_.size() && slice_row_[k] >= 0 ? &rings_->offset[std::size_t(slice_row_[k]) * rings_->bins] : nullptr;
    }
    const RingProfile* rings_ = nullptr;
    std::size_t nx_ = 0;
    std::vector<std::uint32_t> bin_;     // per column; bin + 1 < bins, else weight 0 on bin 0 of a zero row
    std::vector<float> frac_;
    std::vector<std::ptrdiff_t> slice_row_;  // per slice: the profile's slice, -1: none
};

// Rings of gray measured against the binary image (inside may be null; the
// per-slice thresholds carry the z drift), and their removal from a gray
// image of the same geometry.
RingProfile estimate_rings(const Volume<float>& gray, const Volume<uint8_t>& binary, const std::vector<uint8_t>* inside,
                           const TwoPhaseLevels& levels, const std::vector<double>& threshold_per_slice);
void subtract_rings(Volume<float>& gray, const RingProfile& rings);

// The voxels bright splashes lift, as 1 (splash_mask.cpp says how): the
// refinement leaves them out of its edge fits. inside (may be null) limits
// the search to the container; the per-slice thresholds carry the z drift;
// residual_noise is the noise sd left by the smoothing, a Gaussian of 1.5
// scan voxels. scan_voxel_um (<= 0: gray's own voxel) is the scan's voxel
// where gray is a block mean of it (segment --downsample K).
struct SplashMaskReport {
    double level = 0;  // smoothed gray (drift removed) that a splash core exceeds
    std::uint64_t splashes = 0, voxels = 0;
    std::vector<SplashBlob> blobs;  // one per splash painted
};
Volume<uint8_t> splash_mask(const Volume<float>& gray, const std::vector<uint8_t>* inside,
                            const std::vector<double>& threshold_per_slice, double residual_noise,
                            SplashMaskReport& report, double scan_voxel_um = -1);

// Runs the chain above on a gray volume (any scale; spacing from the volume).
PreprocessResult preprocess(const Volume<float>& gray, const PreprocessOptions& options = {},
                            const Progress& progress = {});

// Pieces of the chain, for the stages and tests.
// Removes foreground components (6-connected) smaller than min_voxels;
// returns {components removed, voxels removed}.
std::pair<std::uint64_t, std::uint64_t> remove_small_components(Volume<uint8_t>& binary, std::uint64_t min_voxels);
// Fills background components (6-connected) that touch neither the image
// border nor an excluded voxel (excluded(i) true) and hold at most max_voxels.
std::pair<std::uint64_t, std::uint64_t> fill_enclosed_air(Volume<uint8_t>& binary, std::uint64_t max_voxels,
                                                           const std::vector<uint8_t>* excluded = nullptr);
// Binary opening with a ball of radius r voxels (exact, through distance maps).
std::uint64_t open_binary(Volume<uint8_t>& binary, double r_vox);
// Bead radius from volume and surface of the foreground, R = 3 V / S, the
// surface from the voxel faces divided by 1.5 (the mean overcount of a cube
// face surface); micrometres; 0 when there is no foreground.
double estimate_bead_radius(const Volume<uint8_t>& binary);

}  // namespace tomodem
