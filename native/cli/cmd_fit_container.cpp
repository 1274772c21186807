// tomodem fit-container: the cylinder, bottom plane and hole from a bead list
// (eq. 3 of Tsukahara et al. 2008), optionally the same cylinder from the
// tomograph's bright wall for comparison (CONTRACT.md, "Container").
#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "command.hpp"
#include "progress_bar.hpp"
#include "tomodem/container_fit.hpp"
#include "tomodem/error.hpp"
#include "tomodem/io.hpp"

namespace tomodem::cli {
namespace {

nlohmann::json vec_json(const Vec3& v) { return nlohmann::json::array({v[0], v[1], v[2]}); }

std::string residuals_csv(const BeadList& beads, const ContainerFitResult& r) {
    std::ostringstream o;
    o.precision(10);
    o << "id,wall_residual_um,wall_weight,bottom_residual_um,bottom_weight\n";
    for (std::size_t i = 0; i < beads.size(); ++i) {
        o << beads[i].id << ',' << r.cylinder.residuals_um[i] << ',' << r.cylinder.weights[i] << ','
          << r.bottom.residuals_um[i] << ',' << r.bottom.weights[i] << '\n';
    }
    return o.str();
}

int run(Args& a) {
    const std::string beads_path = a.positional(0, "BEADS.csv");
    const std::string out = a.required("out");
    const auto image = a.option("image");
    ContainerFitOptions opt;
    if (auto h = a.number("hole-radius-um")) {
        if (*h < 0) throw InvalidInput("--hole-radius-um: must be >= 0, got " + std::to_string(*h));
        opt.hole_radius_um = *h;
    }
    if (auto h = a.number("hole-depth-um")) {
        if (*h < 0) throw InvalidInput("--hole-depth-um: must be >= 0, got " + std::to_string(*h));
        opt.hole_depth_um = *h;
    }
    if (auto g = a.number("gap-um")) {
        if (!(*g > 0)) throw InvalidInput("--gap-um: must be > 0, got " + std::to_string(*g));
        opt.cylinder.gap_tolerance_um = *g;
        opt.bottom_gap_tolerance_um = *g;
    }
    opt.accept_ill_conditioned = a.flag("accept-ill-conditioned");
    const auto residuals_path = a.option("residuals");
    WallPointOptions wopt;
    if (auto t = a.number("image-threshold")) wopt.threshold = *t;
    if (auto v = a.triple("image-voxel-um")) wopt.voxel_um = *v;
    if (auto n = a.integer("image-rays")) {
        if (*n < 16 || *n > 100000) throw InvalidInput("--image-rays: must be 16..100000, got " + std::to_string(*n));
        wopt.rays_per_slice = int(*n);
    }
    a.finish(1);

    const BeadList beads = read_beads_csv(beads_path);
    const ProgressCallback bar = terminal_progress();
    const Progress progress(bar, "fit container");
    ContainerFitResult r;
    try {
        r = fit_container(beads, opt, image ? progress.sub(0, 0.2) : progress);
    } catch (const InvalidInput& e) {
        throw InvalidInput(beads_path + ": " + e.what());
    }
    nlohmann::json j = nlohmann::json::parse(format_container_json(r.container));
    j["bottom_rms_residual_um"] = r.bottom.rms_residual_um;
    j["bottom_n_beads_used"] = r.bottom.n_used;
    j["stderr_bottom_deg"] = r.bottom.stderr_angle_deg;
    j["stderr_bottom_um"] = r.bottom.stderr_offset_um;
    j["hole_fitted"] = r.hole.fitted;
    j["hole_n_beads"] = r.hole.n_beads_inside;
    j["hole_note"] = r.hole.note;
    j["wall_largest_empty_arc_deg"] = r.cylinder.largest_empty_arc_deg;
    j["beads_csv"] = beads_path;

    if (image) {
        wopt.axis_point_um = r.container.axis_point_um;
        wopt.axis_dir = r.container.axis_dir;
        // Skip the receptacle bottom plate: start two bead radii above the
        // highest point of the bottom plane inside the cylinder.
        const Vec3& n = r.container.bottom_normal;
        const Vec3 hc = r.container.hole_center();
        const double tilt = std::sqrt(n[0] * n[0] + n[1] * n[1]) / std::max(1e-9, std::fabs(n[2]));
        double rmed = 0;
        for (const auto& b : beads) rmed += b.radius_um;
        rmed /= double(beads.size());
        wopt.z_min_um = hc[2] + r.container.radius_um * tilt + 2 * rmed;
        const WallPoints wall = find_wall_points(*image, wopt, progress.sub(0.2, 0.95, "wall surface"));
        const CylinderFit f = fit_cylinder_to_wall(wall);
        nlohmann::json im;
        im["source"] = "image";
        im["tomogram"] = *image;
        im["axis_point_um"] = vec_json(f.axis_point_um);
        im["axis_dir"] = vec_json(f.axis_dir);
        im["radius_um"] = f.radius_um;
        im["rms_residual_um"] = f.rms_residual_um;
        im["n_points_used"] = f.n_used;
        im["n_points_found"] = wall.points_um.size();
        im["slices_used"] = wall.slices_used;
        im["slices_scanned"] = wall.slices_scanned;
        im["threshold"] = wall.threshold;
        im["stderr_radius_um"] = f.stderr_radius_um;
        im["stderr_axis_deg"] = f.stderr_axis_deg;
        im["stderr_axis_um"] = f.stderr_axis_um;
        im["ill_conditioned"] = f.ill_conditioned;
        if (f.ill_conditioned) r.warnings.push_back("image: " + f.warning);
        j["image_estimate"] = im;
        nlohmann::json cmp;
        cmp["radius_difference_um"] = f.radius_um - r.container.radius_um;
        cmp["axis_angle_deg"] = angle_between_deg(f.axis_dir, r.container.axis_dir);
        cmp["axis_offset_um"] = axis_offset_um(r.container.axis_point_um, r.container.axis_dir, f.axis_point_um,
                                               f.axis_dir, r.container.axis_point_um);
        j["image_minus_beads"] = cmp;
    }
    j["warnings"] = r.warnings;
    if (residuals_path) write_file_atomic(*residuals_path, residuals_csv(beads, r));
    write_file_atomic(out, j.dump(2) + "\n");
    for (const auto& w : r.warnings) std::cerr << "tomodem fit-container: warning: " << w << '\n';
    std::printf("radius %.3f um (+- %.3f), axis tilt %.4f deg from z, axis-bottom angle %.4f deg, %d wall beads, "
                "rms %.3f um\n",
                r.container.radius_um, r.cylinder.stderr_radius_um, angle_between_deg(r.container.axis_dir, {0, 0, 1}),
                *r.container.axis_bottom_angle_deg, r.cylinder.n_used, r.cylinder.rms_residual_um);
    return 0;
}

const CommandRegistration reg{Command{
    "fit-container", "fit the cylinder, bottom plane and hole to a bead list (and the image's wall)",
    "usage: tomodem fit-container BEADS.csv --out CONTAINER.json [options]\n"
    "\n"
    "Fits the container's cylinder (axis and inner radius, eq. 3 of Tsukahara et al. 2008),\n"
    "the receptacle bottom plane and the bottom hole to the beads that touch them. The\n"
    "wall-touching beads are chosen automatically and outliers get zero weight.\n"
    "\n"
    "options:\n"
    "  --out FILE               container JSON (CONTRACT.md keys, standard errors, hole centre)\n"
    "  --image TOMOGRAM         also fit the cylinder to the bright wall's inner surface;\n"
    "                           written as \"image_estimate\" with \"image_minus_beads\"\n"
    "  --image-threshold T      gray level of the wall (default: Otsu)\n"
    "  --image-voxel-um S|SX,SY,SZ   override the tomogram's calibration\n"
    "  --image-rays N           rays per slice (default 360)\n"
    "  --hole-radius-um H       hole radius to write instead of the fitted one\n"
    "  --hole-depth-um C        hole tube length instead of the deepest bead's bottom\n"
    "  --gap-um G               gap tolerance for touching beads (default: automatic)\n"
    "  --accept-ill-conditioned write a fit whose wall beads lie on one side, with a warning\n"
    "  --residuals FILE.csv     per bead: id,wall_residual_um,wall_weight,bottom_residual_um,bottom_weight\n",
    run}};

}  // namespace
}  // namespace tomodem::cli
