// Synthetic tomographs with ground truth: the measuring stick of every
// accuracy claim in TomoDEM (issue 3; docs/phantom.md).
//
// A phantom is (1) a dense random packing of polydisperse glass beads poured
// under gravity into the hourglass container of Tsukahara et al., Phys. Rev. E
// 77, 061306 (2008), Sec. II and Table I (cylinder of inner radius 3.0 mm,
// tilted bottom plate with a central hole and a hole tube down to a shutter),
// made by sequential drop-and-roll deposition (Visscher & Bolsterli 1972)
// followed by a collective overdamped relaxation under gravity; and (2) an 8-bit rendering with the paper's
// artifacts: partial volume, Gaussian PSF, phase-contrast fringes, ring
// artifacts, bright splashes, air bubbles, intensity drift along z, Gaussian
// noise, the bright boron-nitride wall, the bottom plate and the hole tube.
// Every voxel is a pure function of the scene, the parameters and the seed, so
// slabs render independently, in any order and on any number of threads, and
// the same seed gives the same bytes.
//
//   auto spec = tomodem::phantom_preset("medium");
//   spec.seed = 7;
//   tomodem::write_phantom(spec, "out/phantom", /*after_opening=*/false, {});
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "tomodem/beads.hpp"
#include "tomodem/container.hpp"
#include "tomodem/progress.hpp"
#include "tomodem/volume.hpp"

namespace tomodem {

// Bead radii: a normal distribution truncated to [min_um, max_um] (drawn again
// outside). Set 1 of the paper: 275 +- 27 um; set 2 (sieved): 230 +- 16 um in
// 200-250 um.
struct RadiusDistribution {
    double mean_um = 275.0;
    double sd_um = 27.0;
    double min_um = 194.0;  // mean - 3 sd
    double max_um = 356.0;  // mean + 3 sd
};

// The container as built (CONTRACT.md "Container"), in image coordinates.
struct ContainerParams {
    double radius_um = 3000.0;            // inner radius of the BN cylinder
    double wall_thickness_um = 1000.0;    // BN wall (mostly outside the field)
    double hole_radius_um = 1000.0;       // bottom hole (0.75 or 1.0 mm)
    double hole_depth_um = 1000.0;        // hole tube length down to the shutter
    double axis_tilt_deg = 0.8;           // cylinder axis from image z (0.1-1.4)
    double axis_azimuth_deg = 30.0;       // direction of that tilt in the x-y plane
    double bottom_tilt_deg = 0.3;         // bottom normal from the cylinder axis
    double bottom_azimuth_deg = 120.0;
    double axis_offset_x_um = 12.0;       // axis at the bottom plane, from the field centre
    double axis_offset_y_um = -8.0;
    double shutter_height_um = 200.0;     // shutter level above the lowest image plane
    double shutter_thickness_um = 60.0;   // paper shutter
};

struct PackingParams {
    int n_beads = 1105;
    RadiusDistribution radius;
    int aspherical_count = 3;             // a few ellipsoids (prolate spheroids)
    double aspect_min = 1.10;             // long / short semi-axis
    double aspect_max = 1.30;
    double bubble_fraction = 0.05;        // beads with one air bubble inside
    double bubble_radius_min_rel = 0.06;  // bubble radius / bead radius
    double bubble_radius_max_rel = 0.25;
    int relax_iterations = 2000;          // collective relaxation after deposition
    double relax_gravity_rel = 0.003;     // its gravity step per iteration / mean radius
    double relax_shake_rel = 0.02;        // its initial shake / mean radius
    double overlap_tol_um = 0.05;         // largest overlap the settling accepts
};

// Gray levels are of 256; lengths in um. A parameter set to 0 switches its
// artifact off.
struct RenderParams {
    double void_gray = 145.0;             // air between beads (paper Sec. III)
    double glass_gray = 160.0;            // glass
    double wall_gray = 205.0;             // boron-nitride wall, bright
    double plate_gray = 190.0;            // receptacle bottom plate and hole tube
    double shutter_gray = 152.0;          // paper shutter
    double noise_sigma_gray = 14.0;       // CNR 20 log10(15/14) = 0.6 dB
    double psf_sigma_um = 4.0;            // Gaussian PSF before noise (1 voxel; presets scale it)
    int partial_volume = 1;               // 1: voxel box integration (anti-aliased)
    double fringe_gray = 18.0;            // fringe peak at a flat edge, before voxel averaging
    int ring_count = 40;                  // ring artifacts about the rotation axis
    double ring_gray = 10.0;              // their peak amplitude
    double ring_width_min_um = 2.0;       // their Gaussian half-width
    double ring_width_max_um = 8.0;
    double splash_per_mm3 = 0.6;          // bright splashes per mm^3
    double splash_gray = 70.0;            // their peak brightness
    double splash_radius_min_um = 6.0;
    double splash_radius_max_um = 20.0;
    double drift_gray_per_mm = 0.8;       // intensity drift along z
};

struct PhantomSpec {
    std::string preset = "custom";
    std::uint64_t seed = 1;
    Spacing voxel_um{4.0, 4.0, 4.0};
    double field_um = 6396.0;             // field of view in x and y (1599 x 4 um)
    double min_height_um = 0.0;           // the stack is at least this tall (1985 x 4 um for the paper)
    double top_margin_um = 500.0;         // empty space above the packing
    std::string dem_preset;               // scene preset for --after-opening (S4_5 ...)
    ContainerParams container;
    PackingParams packing;
    RenderParams render;
};

// Presets of CONTRACT.md: tiny, small, medium, 3_1, 3_2, 3_3, 4_5, 3b_1, 3b_3,
// 4b_1, 4b_2, 4b_3. voxel_um rescales the grid only (the physics stays).
// Throws InvalidInput naming an unknown preset or a non-positive voxel size.
PhantomSpec phantom_preset(const std::string& name, std::optional<double> voxel_um = std::nullopt);
std::vector<std::string> phantom_preset_names();

// Every named parameter of a spec, for the CLI (--name value) and params.json.
struct PhantomParam {
    std::string name;                     // "noise_sigma_gray"
    std::variant<double*, int*> value;
    std::string help;
};
std::vector<PhantomParam> phantom_parameters(PhantomSpec& spec);
// Throws InvalidInput naming the parameter for a value out of its range.
void validate_phantom_spec(const PhantomSpec& spec);

// A bead of the phantom: the truth (volume-equivalent radius, centroid, shape)
// plus what the renderer needs.
struct PhantomBead {
    Bead bead;                            // truth: id, centre, volume-equivalent radius, shape
    double collision_radius_um = 0.0;     // bounding sphere used for settling
    std::array<double, 3> semi_axes_um{}; // ellipsoid semi-axes (all = r for a sphere)
    std::array<double, 9> rotation{1, 0, 0, 0, 1, 0, 0, 0, 1};  // columns: body axes (row-major 3x3)
    double bubble_radius_um = 0.0;        // 0: no bubble
    Vec3 bubble_centre_um{};
};

struct PhantomScene {
    std::vector<PhantomBead> beads;
    Container container;
    double wall_thickness_um = 0.0;
    double shutter_thickness_um = 0.0;
    Dims dims;
    Spacing spacing;
};

// The container of `p` placed in a field of field_um x field_um whose lowest
// plane is z = 0.
Container make_container(const ContainerParams& p, double field_um);

// Pours the beads of `p` into `c` under gravity (-z). No pair or wall overlaps by more than
// p.overlap_tol_um. Deterministic in seed. Ids run 1..n in deposition order.
std::vector<PhantomBead> pour_packing(const Container& c, const PackingParams& p, std::uint64_t seed,
                                      const Progress& progress = {});

// Packing + container + grid of a spec.
PhantomScene build_phantom_scene(const PhantomSpec& spec, const Progress& progress = {});

// Largest overlap (um) between two beads (collision spheres) or a bead and a
// wall (cylinder, plate, hole tube, shutter); <= 0 when nothing overlaps.
struct OverlapReport {
    double max_pair_um = 0.0;
    double max_wall_um = 0.0;
    std::int64_t worst_pair_a = 0, worst_pair_b = 0, worst_wall_id = 0;
};
OverlapReport measure_overlaps(const std::vector<PhantomBead>& beads, const Container& c);

// Solid fraction of the beads' spheres (truth radius) inside the cylinder of
// radius c.radius_um - wall_margin_um about the axis and between heights z_lo
// and z_hi above the bottom plane (measured along the axis), by counting a
// regular grid of `samples_per_axis`^3 points.
double packing_fraction(const BeadList& beads, const Container& c, double wall_margin_um, double z_lo_um,
                        double z_hi_um, int samples_per_axis = 96);

// Renders slices [k0, k0 + count) of the scene into out (count * nx * ny
// bytes, x fastest). `noise_seed` feeds the noise, splashes and rings; the
// same scene, parameters and seed give the same bytes for any slab split and
// thread count.
void render_slab(const PhantomScene& scene, const RenderParams& r, std::uint64_t noise_seed, std::size_t k0,
                 std::size_t count, std::uint8_t* out);
Volume<std::uint8_t> render_volume(const PhantomScene& scene, const RenderParams& r, std::uint64_t noise_seed);

// Streams the rendering to a calibrated TIFF stack slab by slab (peak memory
// one slab, never the volume).
void write_phantom_tiff(const std::string& path, const PhantomScene& scene, const RenderParams& r,
                        std::uint64_t noise_seed, const Progress& progress = {});

// params.json: every parameter, the seed, the grid, counts and the truth of
// every inclusion (bubbles, ellipsoids).
std::string phantom_params_json(const PhantomSpec& spec, const PhantomScene& scene);

// Truth as a bead list (shape column filled).
BeadList phantom_truth(const PhantomScene& scene);

// Writes DIR/tomogram.tif, DIR/truth.csv, DIR/container.json, DIR/params.json;
// with after_opening also DIR/tomogram_after.tif and DIR/truth_after.csv (the
// packing after a DEM run with the hole open, same ids, discharged beads
// removed).
void write_phantom(const PhantomSpec& spec, const std::string& dir, bool after_opening,
                   const Progress& progress = {});

}  // namespace tomodem
