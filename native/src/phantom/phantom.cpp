#include <sys/resource.h>
// Phantom presets, named parameters, container placement, params.json and the
// files of `tomodem phantom` (CONTRACT.md). Presets of Table I of Tsukahara et
// al. (2008) use the paper's container and bead sets at 4 um voxels; the axis
// and bottom tilts of each preset are chosen inside the paper's range
// (0.1-1.4 deg), not measured values, and are recorded in params.json.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>

#include "phantom/geometry.hpp"
#include "phantom/random.hpp"
#include "tomodem/error.hpp"
#include "tomodem/io.hpp"
#include "tomodem/phantom.hpp"
#include "tomodem/resources.hpp"
#include "tomodem/version.hpp"

namespace tomodem {

BeadList settle_after_opening(const PhantomScene& scene, const std::string& dem_preset, std::uint64_t seed,
                              const Progress& progress);  // after_opening.cpp

namespace {

using namespace phantom_detail;

constexpr double kDeg = std::numbers::pi / 180.0;

RadiusDistribution set1() { return {275.0, 27.0, 194.0, 356.0}; }
RadiusDistribution set2() { return {230.0, 16.0, 200.0, 250.0}; }

struct PaperRow {
    const char* name;
    int n;
    bool set2;
    double hole_mm, tilt_deg, azimuth_deg, bottom_deg;
    const char* dem;
};
// Bead counts of Table II; hole radii of Table I.
constexpr PaperRow kPaper[] = {
    {"3_1", 1041, false, 0.75, 0.5, 20, 0.25, "S3_1"},    {"3_2", 1045, false, 0.75, 0.9, 140, 0.35, "S3_2"},
    {"3_3", 1030, false, 0.75, 1.2, 250, 0.2, "S3_3"},    {"4_5", 1105, false, 1.0, 0.8, 30, 0.3, "S4_5"},
    {"3b_1", 1950, true, 0.75, 0.3, 80, 0.3, "S3b_1"},    {"3b_3", 1889, true, 0.75, 1.0, 200, 0.15, "S3b_3"},
    {"4b_1", 1911, true, 1.0, 0.6, 310, 0.25, "S4b_1"},   {"4b_2", 1950, true, 1.0, 1.4, 170, 0.4, "S4b_2"},
    {"4b_3", 1899, true, 1.0, 0.1, 60, 0.2, "S4b_3_a"},
};

// Artifacts tied to the detector pixel follow the voxel size.
void scale_to_voxel(PhantomSpec& s, double v) {
    s.voxel_um = {v, v, v};
    s.render.psf_sigma_um = 1.0 * v;
    s.render.ring_width_min_um = 0.5 * v;
    s.render.ring_width_max_um = 2.0 * v;
    s.render.splash_radius_min_um = 1.5 * v;
    s.render.splash_radius_max_um = 5.0 * v;
}

}  // namespace

std::vector<std::string> phantom_preset_names() {
    std::vector<std::string> names = {"tiny", "small", "medium"};
    for (const auto& r : kPaper) names.emplace_back(r.name);
    return names;
}

PhantomSpec phantom_preset(const std::string& name, std::optional<double> voxel_um) {
    if (voxel_um && !(*voxel_um > 0 && std::isfinite(*voxel_um))) {
        throw InvalidInput("--voxel-um: " + std::to_string(*voxel_um) + " must be a positive number");
    }
    PhantomSpec s;
    s.preset = name;
    double v = 4.0;
    if (name == "tiny") {
        s.container.radius_um = 1100;
        s.container.wall_thickness_um = 300;
        s.container.hole_radius_um = 375;
        s.container.hole_depth_um = 500;
        s.container.shutter_height_um = 150;
        s.field_um = 2 * (1100 + 250);
        s.top_margin_um = 300;
        s.packing.n_beads = 40;
        s.packing.aspherical_count = 2;
        s.packing.bubble_fraction = 0.1;
        s.render.ring_count = 10;
        s.dem_preset = "S3_1";
        v = 50.0;
    } else if (name == "small") {
        s.container.radius_um = 2000;
        s.container.wall_thickness_um = 500;
        s.container.hole_radius_um = 500;
        s.field_um = 2 * (2000 + 250);
        s.packing.n_beads = 300;
        s.render.ring_count = 20;
        s.dem_preset = "S3_1";
        v = 25.0;
    } else if (name == "medium") {
        s.packing.n_beads = 1000;
        s.dem_preset = "S4_5";
        v = 27.5;  // mean radius 10 voxels
    } else {
        const PaperRow* row = nullptr;
        for (const auto& r : kPaper)
            if (name == r.name) row = &r;
        if (!row) {
            std::string list;
            for (const auto& n : phantom_preset_names()) list += (list.empty() ? "" : ", ") + n;
            throw InvalidInput("--preset: unknown phantom preset '" + name + "' (one of " + list + ")");
        }
        s.packing.n_beads = row->n;
        s.packing.radius = row->set2 ? set2() : set1();
        s.container.hole_radius_um = row->hole_mm * 1000.0;
        s.container.axis_tilt_deg = row->tilt_deg;
        s.container.axis_azimuth_deg = row->azimuth_deg;
        s.container.bottom_tilt_deg = row->bottom_deg;
        s.min_height_um = 1985 * 4.0;
        s.dem_preset = row->dem;
    }
    scale_to_voxel(s, voxel_um.value_or(v));
    return s;
}

std::vector<PhantomParam> phantom_parameters(PhantomSpec& s) {
    auto& c = s.container;
    auto& p = s.packing;
    auto& r = s.render;
    return {
        {"field_um", &s.field_um, "field of view in x and y (um)"},
        {"min_height_um", &s.min_height_um, "the stack is at least this tall (um)"},
        {"top_margin_um", &s.top_margin_um, "empty space above the packing (um)"},
        {"container_radius_um", &c.radius_um, "inner radius of the cylinder (um)"},
        {"wall_thickness_um", &c.wall_thickness_um, "boron-nitride wall thickness (um)"},
        {"hole_radius_um", &c.hole_radius_um, "bottom hole radius (um)"},
        {"hole_depth_um", &c.hole_depth_um, "hole tube length down to the shutter (um)"},
        {"axis_tilt_deg", &c.axis_tilt_deg, "cylinder axis tilt from image z (deg)"},
        {"axis_azimuth_deg", &c.axis_azimuth_deg, "direction of the axis tilt (deg)"},
        {"bottom_tilt_deg", &c.bottom_tilt_deg, "bottom normal tilt from the axis (deg)"},
        {"bottom_azimuth_deg", &c.bottom_azimuth_deg, "direction of the bottom tilt (deg)"},
        {"axis_offset_x_um", &c.axis_offset_x_um, "axis x offset from the field centre (um)"},
        {"axis_offset_y_um", &c.axis_offset_y_um, "axis y offset from the field centre (um)"},
        {"shutter_height_um", &c.shutter_height_um, "shutter level above the lowest plane (um)"},
        {"shutter_thickness_um", &c.shutter_thickness_um, "paper shutter thickness (um)"},
        {"n_beads", &p.n_beads, "number of beads poured"},
        {"radius_mean_um", &p.radius.mean_um, "mean bead radius (um)"},
        {"radius_sd_um", &p.radius.sd_um, "bead radius standard deviation (um)"},
        {"radius_min_um", &p.radius.min_um, "smallest bead radius (um)"},
        {"radius_max_um", &p.radius.max_um, "largest bead radius (um)"},
        {"aspherical_count", &p.aspherical_count, "number of ellipsoidal beads"},
        {"aspect_min", &p.aspect_min, "smallest ellipsoid aspect ratio"},
        {"aspect_max", &p.aspect_max, "largest ellipsoid aspect ratio"},
        {"bubble_fraction", &p.bubble_fraction, "fraction of beads with an air bubble"},
        {"bubble_radius_min_rel", &p.bubble_radius_min_rel, "smallest bubble radius / bead radius"},
        {"bubble_radius_max_rel", &p.bubble_radius_max_rel, "largest bubble radius / bead radius"},
        {"relax_iterations", &p.relax_iterations, "collective relaxation iterations after deposition"},
        {"relax_gravity_rel", &p.relax_gravity_rel, "relaxation gravity step / mean radius"},
        {"relax_shake_rel", &p.relax_shake_rel, "relaxation initial shake / mean radius"},
        {"overlap_tol_um", &p.overlap_tol_um, "largest overlap the settling accepts (um)"},
        {"void_gray", &r.void_gray, "gray level of air"},
        {"glass_gray", &r.glass_gray, "gray level of glass"},
        {"wall_gray", &r.wall_gray, "gray level of the boron-nitride wall"},
        {"plate_gray", &r.plate_gray, "gray level of the bottom plate and hole tube"},
        {"shutter_gray", &r.shutter_gray, "gray level of the paper shutter"},
        {"noise_sigma_gray", &r.noise_sigma_gray, "Gaussian noise standard deviation (gray)"},
        {"psf_sigma_um", &r.psf_sigma_um, "Gaussian PSF standard deviation (um)"},
        {"partial_volume", &r.partial_volume, "1: integrate each voxel's box (anti-aliasing)"},
        {"fringe_gray", &r.fringe_gray, "phase-contrast fringe peak (gray)"},
        {"ring_count", &r.ring_count, "number of ring artifacts"},
        {"ring_gray", &r.ring_gray, "ring artifact peak amplitude (gray)"},
        {"ring_width_min_um", &r.ring_width_min_um, "narrowest ring (um)"},
        {"ring_width_max_um", &r.ring_width_max_um, "widest ring (um)"},
        {"splash_per_mm3", &r.splash_per_mm3, "bright splashes per mm^3"},
        {"splash_gray", &r.splash_gray, "splash peak brightness (gray)"},
        {"splash_radius_min_um", &r.splash_radius_min_um, "smallest splash (um)"},
        {"splash_radius_max_um", &r.splash_radius_max_um, "largest splash (um)"},
        {"drift_gray_per_mm", &r.drift_gray_per_mm, "intensity drift along z (gray per mm)"},
    };
}

void validate_phantom_spec(const PhantomSpec& spec) {
    PhantomSpec s = spec;
    for (const auto& p : phantom_parameters(s)) {
        if (const auto* d = std::get_if<double*>(&p.value); d && !std::isfinite(**d)) {
            throw InvalidInput(p.name + ": value is not finite");
        }
    }
    auto need = [](bool ok, const std::string& what) {
        if (!ok) throw InvalidInput(what);
    };
    const auto& c = s.container;
    const auto& k = s.packing;
    const auto& r = s.render;
    need(s.voxel_um.x > 0 && s.voxel_um.y > 0 && s.voxel_um.z > 0, "voxel_um: must be positive");
    need(c.radius_um > 0, "container_radius_um: " + std::to_string(c.radius_um) + " must be positive");
    need(s.field_um > 0 && s.field_um / s.voxel_um.x < 65536, "field_um: " + std::to_string(s.field_um) +
                                                                  " must be positive and under 65536 voxels");
    need(c.hole_radius_um >= 0 && c.hole_radius_um < c.radius_um,
         "hole_radius_um: " + std::to_string(c.hole_radius_um) + " must lie in [0, container_radius_um)");
    need(c.hole_depth_um >= 0, "hole_depth_um: must not be negative");
    need(c.wall_thickness_um >= 0 && c.shutter_thickness_um >= 0, "wall/shutter thickness: must not be negative");
    need(std::abs(c.axis_tilt_deg) < 20 && std::abs(c.bottom_tilt_deg) < 20, "axis_tilt_deg/bottom_tilt_deg: must be under 20 deg");
    need(k.n_beads >= 1, "n_beads: " + std::to_string(k.n_beads) + " must be at least 1");
    need(k.radius.min_um > 0 && k.radius.min_um <= k.radius.mean_um && k.radius.mean_um <= k.radius.max_um &&
             k.radius.sd_um >= 0,
         "radius_*_um: need 0 < radius_min_um <= radius_mean_um <= radius_max_um and radius_sd_um >= 0");
    need(2 * k.radius.max_um * k.aspect_max < 2 * c.radius_um, "radius_max_um: beads wider than the container");
    need(k.aspherical_count >= 0 && k.aspherical_count <= k.n_beads, "aspherical_count: must lie in [0, n_beads]");
    need(k.aspect_min >= 1 && k.aspect_max >= k.aspect_min && k.aspect_max <= 3, "aspect_min/aspect_max: need 1 <= min <= max <= 3");
    need(k.bubble_fraction >= 0 && k.bubble_fraction <= 1, "bubble_fraction: must lie in [0, 1]");
    need(k.bubble_radius_min_rel > 0 && k.bubble_radius_max_rel >= k.bubble_radius_min_rel && k.bubble_radius_max_rel <= 0.5,
         "bubble_radius_*_rel: need 0 < min <= max <= 0.5");
    need(k.relax_iterations >= 0 && k.relax_iterations <= 1000000, "relax_iterations: must lie in [0, 1000000]");
    need(k.relax_gravity_rel >= 0 && k.relax_gravity_rel <= 0.05, "relax_gravity_rel: must lie in [0, 0.05]");
    need(k.relax_shake_rel >= 0 && k.relax_shake_rel <= 0.2, "relax_shake_rel: must lie in [0, 0.2]");
    need(k.overlap_tol_um > 0, "overlap_tol_um: must be positive");
    need(r.noise_sigma_gray >= 0 && r.psf_sigma_um >= 0 && r.fringe_gray >= 0 && r.ring_gray >= 0 &&
             r.splash_gray >= 0 && r.splash_per_mm3 >= 0,
         "noise/psf/fringe/ring/splash: must not be negative");
    need(r.partial_volume == 0 || r.partial_volume == 1, "partial_volume: must be 0 or 1");
    need(r.ring_count >= 0 && r.ring_count <= 100000, "ring_count: must lie in [0, 100000]");
    need(r.ring_width_min_um > 0 && r.ring_width_max_um >= r.ring_width_min_um, "ring_width_*_um: need 0 < min <= max");
    need(r.splash_radius_min_um > 0 && r.splash_radius_max_um >= r.splash_radius_min_um, "splash_radius_*_um: need 0 < min <= max");
}

Container make_container(const ContainerParams& p, double field_um) {
    const double t = p.axis_tilt_deg * kDeg, a = p.axis_azimuth_deg * kDeg;
    const Vec3 axis = {std::sin(t) * std::cos(a), std::sin(t) * std::sin(a), std::cos(t)};
    // Azimuths of the bottom tilt are measured from the image x axis projected
    // on the plane normal to the cylinder axis.
    const Vec3 e1 = normalized(sub(Vec3{1, 0, 0}, scale(axis, axis[0])));
    const Vec3 e2 = cross(axis, e1);
    const double b = p.bottom_tilt_deg * kDeg, ba = p.bottom_azimuth_deg * kDeg;
    const Vec3 n = normalized(add(scale(axis, std::cos(b)),
                                  scale(add(scale(e1, std::cos(ba)), scale(e2, std::sin(ba))), std::sin(b))));
    const Vec3 hole = {0.5 * field_um + p.axis_offset_x_um, 0.5 * field_um + p.axis_offset_y_um,
                       p.shutter_height_um + p.hole_depth_um * n[2]};
    Container c;
    c.axis_point_um = hole;
    c.axis_dir = axis;
    c.radius_um = p.radius_um;
    c.bottom_point_um = hole;
    c.bottom_normal = n;
    c.hole_radius_um = p.hole_radius_um;
    c.hole_depth_um = p.hole_depth_um;
    c.hole_center_um = hole;
    return c;
}

PhantomScene build_phantom_scene(const PhantomSpec& spec, const Progress& progress) {
    validate_phantom_spec(spec);
    PhantomScene sc;
    sc.container = make_container(spec.container, spec.field_um);
    sc.wall_thickness_um = spec.container.wall_thickness_um;
    sc.shutter_thickness_um = spec.container.shutter_thickness_um;
    sc.spacing = spec.voxel_um;
    sc.beads = pour_packing(sc.container, spec.packing, spec.seed, progress);
    double top = 0;
    for (const auto& b : sc.beads) top = std::max(top, b.bead.centre_um[2] + b.collision_radius_um);
    const double height = std::max(spec.min_height_um, top + spec.top_margin_um);
    sc.dims.nx = static_cast<std::size_t>(std::lround(spec.field_um / spec.voxel_um.x));
    sc.dims.ny = static_cast<std::size_t>(std::lround(spec.field_um / spec.voxel_um.y));
    sc.dims.nz = static_cast<std::size_t>(std::ceil(height / spec.voxel_um.z - 1e-9));
    return sc;
}

BeadList phantom_truth(const PhantomScene& scene) {
    BeadList out;
    out.reserve(scene.beads.size());
    for (const auto& b : scene.beads) out.push_back(b.bead);
    return out;
}

std::string phantom_params_json(const PhantomSpec& spec, const PhantomScene& scene) {
    using nlohmann::ordered_json;
    ordered_json j;
    j["tomodem_version"] = version();
    j["preset"] = spec.preset;
    j["seed"] = spec.seed;
    j["voxel_um"] = {spec.voxel_um.x, spec.voxel_um.y, spec.voxel_um.z};
    j["dims"] = {scene.dims.nx, scene.dims.ny, scene.dims.nz};
    j["dem_preset"] = spec.dem_preset;
    PhantomSpec s = spec;
    ordered_json params;
    for (const auto& p : phantom_parameters(s)) {
        if (const auto* d = std::get_if<double*>(&p.value)) params[p.name] = **d;
        else params[p.name] = *std::get<int*>(p.value);
    }
    j["parameters"] = params;
    const Spacing& h = spec.voxel_um;
    const double box = spec.render.partial_volume ? (h.x * h.x + h.y * h.y + h.z * h.z) / 36.0 : 0.0;
    j["effective_blur_sigma_um"] = std::sqrt(spec.render.psf_sigma_um * spec.render.psf_sigma_um + box);
    j["cnr_db"] = spec.render.noise_sigma_gray > 0
                      ? 20.0 * std::log10(std::abs(spec.render.glass_gray - spec.render.void_gray) / spec.render.noise_sigma_gray)
                      : 0.0;
    j["n_beads"] = scene.beads.size();
    const auto ov = measure_overlaps(scene.beads, scene.container);
    j["max_pair_overlap_um"] = std::max(0.0, ov.max_pair_um);
    j["max_wall_overlap_um"] = std::max(0.0, ov.max_wall_um);
    ordered_json bubbles = ordered_json::array(), asph = ordered_json::array();
    for (const auto& b : scene.beads) {
        if (b.bubble_radius_um > 0) {
            bubbles.push_back({{"id", b.bead.id},
                               {"centre_um", b.bubble_centre_um},
                               {"r_um", b.bubble_radius_um}});
        }
        if (b.bead.shape == "ellipsoid") {
            asph.push_back({{"id", b.bead.id},
                            {"semi_axes_um", b.semi_axes_um},
                            {"rotation_row_major", b.rotation},
                            {"volume_equivalent_r_um", b.bead.radius_um}});
        }
    }
    j["bubbles"] = bubbles;
    j["aspherical"] = asph;
    j["noise_seed"] = hash2(spec.seed, 1);
    return j.dump(2) + "\n";
}

namespace {
// Refuses, before any folder or file is made, a stack that the disk (or the
// process's file-size limit) cannot hold: writing until the disk is full
// would leave nothing usable and fill the disk for everyone else.
void check_phantom_fits(const PhantomScene& scene, const std::string& dir, bool after_opening) {
    const std::uint64_t slice = checked_product({scene.dims.nx, scene.dims.ny}, "phantom: slice size");
    const std::uint64_t stack = checked_product({slice, scene.dims.nz}, "phantom: stack size");
    const std::string size = std::to_string(scene.dims.nx) + " x " + std::to_string(scene.dims.ny) + " x " +
                             std::to_string(scene.dims.nz);
    struct rlimit lim {};
    if (::getrlimit(RLIMIT_FSIZE, &lim) == 0 && lim.rlim_cur != RLIM_INFINITY && stack > lim.rlim_cur) {
        throw ResourceLimit("phantom: the " + size + " stack needs " + format_bytes(stack) + ", above the file size limit of " +
                            format_bytes(lim.rlim_cur) + "; use a larger --voxel-um");
    }
    std::filesystem::path probe = std::filesystem::absolute(dir);
    while (!probe.empty() && !std::filesystem::exists(probe)) probe = probe.parent_path();
    std::error_code ec;
    const auto space = std::filesystem::space(probe, ec);
    const std::uint64_t total = stack * (after_opening ? 2 : 1);
    if (!ec && total > space.available) {
        throw ResourceLimit("phantom: the " + size + " stack needs " + format_bytes(total) + ", " + format_bytes(space.available) +
                            " free in " + probe.string() + "; use a larger --voxel-um");
    }
}
}  // namespace

void write_phantom(const PhantomSpec& spec, const std::string& dir, bool after_opening, const Progress& progress) {
    validate_phantom_spec(spec);
    const double pack_end = after_opening ? 0.15 : 0.3;
    const PhantomScene scene = build_phantom_scene(spec, progress.sub(0.0, pack_end, "pouring"));
    check_phantom_fits(scene, dir, after_opening);
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) throw IoError(dir + ": cannot create the output folder (" + ec.message() + ")");
    const std::filesystem::path d(dir);
    BeadList after;
    if (after_opening) {
        after = settle_after_opening(scene, spec.dem_preset, spec.seed, progress.sub(pack_end, 0.55, "opening"));
    }
    const double render_start = after_opening ? 0.55 : pack_end;
    const double render_end = after_opening ? 0.78 : 1.0;
    write_phantom_tiff((d / "tomogram.tif").string(), scene, spec.render, hash2(spec.seed, 1),
                       progress.sub(render_start, render_end, "rendering"));
    write_beads_csv((d / "truth.csv").string(), phantom_truth(scene));
    write_container_json((d / "container.json").string(), scene.container);
    if (after_opening) {
        PhantomScene later = scene;
        std::map<std::int64_t, const Bead*> by_id;
        for (const auto& b : after) by_id[b.id] = &b;
        std::vector<PhantomBead> kept;
        for (auto pb : scene.beads) {
            const auto it = by_id.find(pb.bead.id);
            if (it == by_id.end()) continue;
            const Vec3 shift = sub(it->second->centre_um, pb.bead.centre_um);
            pb.bead.centre_um = it->second->centre_um;
            // Bubbles travel with their bead; orientations are not tracked by
            // the sphere DEM, so ellipsoids keep theirs.
            if (pb.bubble_radius_um > 0) pb.bubble_centre_um = add(pb.bubble_centre_um, shift);
            kept.push_back(pb);
        }
        later.beads = std::move(kept);
        write_phantom_tiff((d / "tomogram_after.tif").string(), later, spec.render, hash2(spec.seed, 2),
                           progress.sub(render_end, 1.0, "rendering after"));
        write_beads_csv((d / "truth_after.csv").string(), phantom_truth(later));
    }
    write_file_atomic((d / "params.json").string(), phantom_params_json(spec, scene));
    progress.report(1.0);
}

}  // namespace tomodem
