// The container estimate straight from the tomograph (issue 5, item 2): the
// bright wall's inner surface found slice by slice along rays from the axis,
// then the cylinder fit of eq. (3) with zero offsets. Reads one slice at a time
// through TiffSlabReader, so a 5 GB stack costs one slice of memory.
#include <algorithm>
#include <cmath>

#include "container/robust_fit.hpp"
#include "tomodem/container_fit.hpp"
#include "tomodem/error.hpp"
#include "tomodem/volume.hpp"

namespace tomodem {

namespace {

constexpr double kPi = 3.14159265358979323846;

// Otsu's threshold over a 256-bin histogram of the values.
double otsu_threshold(const std::vector<float>& v) {
    if (v.empty()) throw InvalidInput("wall estimate: no voxels to threshold");
    const auto [mn_it, mx_it] = std::minmax_element(v.begin(), v.end());
    const double mn = *mn_it, mx = *mx_it;
    if (!(mx > mn)) throw InvalidInput("wall estimate: the image is constant, no wall to find");
    constexpr int kBins = 256;
    std::vector<double> h(kBins, 0.0);
    const double w = (mx - mn) / kBins;
    for (float x : v) h[std::min(kBins - 1, int((x - mn) / w))] += 1;
    double total = double(v.size()), sum = 0;
    for (int i = 0; i < kBins; ++i) sum += i * h[i];
    double w0 = 0, sum0 = 0, best = -1;
    int best_i = kBins / 2;
    for (int i = 0; i < kBins - 1; ++i) {
        w0 += h[i];
        sum0 += i * h[i];
        const double w1 = total - w0;
        if (w0 <= 0 || w1 <= 0) continue;
        const double m0 = sum0 / w0, m1 = (sum - sum0) / w1;
        const double between = w0 * w1 * (m0 - m1) * (m0 - m1);
        if (between > best) {
            best = between;
            best_i = i;
        }
    }
    return mn + (best_i + 1) * w;
}

struct SliceImage {
    const float* data;
    std::size_t nx, ny;
    double sx, sy;
    // Bilinear value at (x, y) um; voxel centres at ((i+0.5) sx, (j+0.5) sy).
    bool sample(double x, double y, double& out) const {
        const double fi = x / sx - 0.5, fj = y / sy - 0.5;
        if (!(fi >= 0 && fj >= 0 && fi <= double(nx - 1) && fj <= double(ny - 1))) return false;
        const std::size_t i = std::min(std::size_t(fi), nx - 2), j = std::min(std::size_t(fj), ny - 2);
        const double a = fi - double(i), b = fj - double(j);
        const float* p = data + j * nx + i;
        out = (1 - b) * ((1 - a) * p[0] + a * p[1]) + b * ((1 - a) * p[nx] + a * p[nx + 1]);
        return true;
    }
};

}  // namespace

WallPoints find_wall_points(const std::string& tomogram, const WallPointOptions& opt, const Progress& progress) {
    TiffSlabReader rd(tomogram);
    const TiffStackInfo info = rd.info();
    const std::size_t nx = info.dims.nx, ny = info.dims.ny, nz = info.dims.nz;
    if (nx < 8 || ny < 8 || nz < 1) {
        throw InvalidInput(tomogram + ": " + std::to_string(nx) + "x" + std::to_string(ny) +
                           " slices are too small to find a wall in");
    }
    double sx = info.spacing.x, sy = info.spacing.y, sz = info.spacing.z;
    if (opt.voxel_um) {
        sx = (*opt.voxel_um)[0];
        sy = (*opt.voxel_um)[1];
        sz = (*opt.voxel_um)[2];
    }
    if (!(sx > 0 && sy > 0 && sz > 0)) throw InvalidInput(tomogram + ": voxel size must be positive");
    if (opt.rays_per_slice < 16) throw InvalidInput("wall estimate: at least 16 rays per slice are needed");
    const std::size_t step = opt.slice_step > 0 ? opt.slice_step : std::max<std::size_t>(1, (nz + 199) / 200);
    std::vector<std::size_t> slices;
    for (std::size_t k = step / 2; k < nz; k += step) {
        const double z = (double(k) + 0.5) * sz;
        if (opt.z_min_um && z < *opt.z_min_um) continue;
        if (opt.z_max_um && z > *opt.z_max_um) continue;
        slices.push_back(k);
    }
    if (slices.empty()) throw InvalidInput(tomogram + ": no slice lies within the requested height range");

    WallPoints out;
    out.voxel_um = 0.5 * (sx + sy);
    out.slices_scanned = slices.size();
    if (opt.threshold) {
        out.threshold = *opt.threshold;
    } else {
        // Otsu over up to 16 of the slices, evenly spread.
        std::vector<float> sample;
        const std::size_t n_s = std::min<std::size_t>(16, slices.size());
        for (std::size_t s = 0; s < n_s; ++s) {
            const std::size_t k = slices[s * slices.size() / n_s];
            const Volume<float> sl = rd.read_slab<float>(k, 1);
            const std::size_t stride = std::max<std::size_t>(1, sl.size() / 200000);
            for (std::size_t i = 0; i < sl.size(); i += stride) sample.push_back(sl.values()[i]);
        }
        out.threshold = otsu_threshold(sample);
    }
    const double thr = out.threshold;
    const double ds = 0.5 * std::min(sx, sy);
    const double min_run = opt.min_wall_thickness_um.value_or(4.0 * out.voxel_um);
    const int n_rays = opt.rays_per_slice;

    struct SliceResult {
        std::vector<Vec3> pts;
        double median_rho = 0;
    };
    std::vector<SliceResult> per_slice(slices.size());
    for (std::size_t s = 0; s < slices.size(); ++s) {
        progress.report(double(s) / double(slices.size()));
        const std::size_t k = slices[s];
        const double z = (double(k) + 0.5) * sz;
        double ox = 0.5 * double(nx) * sx, oy = 0.5 * double(ny) * sy;
        if (opt.axis_point_um && opt.axis_dir && std::fabs((*opt.axis_dir)[2]) > 1e-6) {
            const Vec3& q = *opt.axis_point_um;
            const Vec3& u = *opt.axis_dir;
            const double t = (z - q[2]) / u[2];
            ox = q[0] + t * u[0];
            oy = q[1] + t * u[1];
        }
        const Volume<float> sl = rd.read_slab<float>(k, 1);
        const SliceImage img{sl.data(), nx, ny, sx, sy};
        std::vector<double> rho(std::size_t(n_rays), -1.0);
#pragma omp parallel for schedule(static)
        for (int j = 0; j < n_rays; ++j) {
            const double th = 2 * kPi * j / n_rays, cx = std::cos(th), cy = std::sin(th);
            std::vector<double> v;
            double val;
            while (img.sample(ox + double(v.size()) * ds * cx, oy + double(v.size()) * ds * cy, val)) v.push_back(val);
            if (v.size() < 3) continue;
            // Outermost bright run thick enough to be the wall (or reaching the border).
            std::ptrdiff_t m = std::ptrdiff_t(v.size()) - 1;
            while (m >= 0) {
                while (m >= 0 && v[std::size_t(m)] < thr) --m;
                if (m < 0) break;
                const std::ptrdiff_t end = m;
                while (m >= 0 && v[std::size_t(m)] >= thr) --m;
                const std::ptrdiff_t start = m + 1;  // first bright sample of the run
                const bool at_border = end == std::ptrdiff_t(v.size()) - 1;
                if (double(end - start + 1) * ds < min_run && !at_border) continue;
                if (start == 0) break;  // bright from the origin on: no inner surface on this ray
                const double a = v[std::size_t(start - 1)], b = v[std::size_t(start)];
                const double frac = b > a ? (thr - a) / (b - a) : 0.5;
                rho[std::size_t(j)] = (double(start - 1) + frac) * ds;
                break;
            }
        }
        SliceResult& r = per_slice[s];
        std::vector<double> good;
        for (int j = 0; j < n_rays; ++j) {
            if (rho[std::size_t(j)] < 0) continue;
            const double th = 2 * kPi * j / n_rays;
            r.pts.push_back({ox + rho[std::size_t(j)] * std::cos(th), oy + rho[std::size_t(j)] * std::sin(th), z});
            good.push_back(rho[std::size_t(j)]);
        }
        if (good.size() * 2 < std::size_t(n_rays)) r.pts.clear();  // the wall is not seen all round
        r.median_rho = detail::median_of(good);
    }
    // Keep the slices whose surface radius agrees with the others' (the bottom
    // plate, the hole and slices past the wall's end do not).
    std::vector<double> rhos;
    for (const auto& r : per_slice)
        if (!r.pts.empty()) rhos.push_back(r.median_rho);
    if (rhos.empty()) {
        throw InvalidInput(tomogram + ": no slice shows a bright wall all round (threshold " + std::to_string(thr) +
                           "); give --image-threshold or check the image");
    }
    const double rho_med = detail::median_of(rhos);
    out.median_radius_um = rho_med;
    const double tol = std::max(3.0 * out.voxel_um, 0.05 * rho_med);
    for (std::size_t s = 0; s < per_slice.size(); ++s) {
        const auto& r = per_slice[s];
        if (r.pts.empty() || std::fabs(r.median_rho - rho_med) > tol) continue;
        ++out.slices_used;
        for (const auto& p : r.pts) {
            out.points_um.push_back(p);
            out.slice_of_point.push_back(slices[s]);
        }
    }
    progress.report(1.0);
    return out;
}

CylinderFit fit_cylinder_to_wall(const WallPoints& wall, const CylinderFitOptions& opt) {
    if (wall.points_um.size() < 6) {
        throw InvalidInput("wall estimate: " + std::to_string(wall.points_um.size()) +
                           " wall surface points found; at least 6 are needed");
    }
    CylinderFitOptions o = opt;
    if (!o.initial_radius_um && wall.median_radius_um > 0) o.initial_radius_um = wall.median_radius_um;
    const std::vector<double> zero(wall.points_um.size(), 0.0);
    // Length scale 20 voxels: the automatic gap tolerance is then 0.2 to 3 voxels.
    return fit_cylinder_points(wall.points_um, zero, 20.0 * wall.voxel_um, o);
}

}  // namespace tomodem
