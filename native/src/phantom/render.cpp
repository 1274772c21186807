// Rendering a phantom scene as an 8-bit tomogram, slab by slab.
//
// Every bead is drawn analytically, already blurred: a ball of radius R
// convolved with an isotropic Gaussian of width s has, at distance rho from
// its centre (Phi_s, phi_s: the Gaussian's CDF and density),
//     f(rho) = Phi_s(rho + R) - Phi_s(rho - R) + s^2/rho [phi_s(rho + R) - phi_s(rho - R)],
// and s^2 = psf^2 + h^2/12 adds the voxel's box integration (partial volume),
// so sampling f at voxel centres gives the anti-aliased, PSF-blurred image
// without a numerical convolution: every voxel is a pure function of the scene,
// slabs need no halo, and the sum of the image is the beads' volume. Ellipsoids
// use the same formula after the volume-preserving map that turns them into
// their volume-equivalent sphere. Phase contrast adds -kappa * Laplacian of the
// blurred glass fraction (transport-of-intensity, near-field regime), bright
// inside a glass/air interface and dark outside; the Laplacian integrates to
// zero and has zero first moment, so the fringe changes neither a bead's
// gray-level volume nor its centroid:
//     lap f(rho) = [phi_s(rho+R) - phi_s(rho-R) + R/s^2 ((rho+R) phi_s(rho+R) + (rho-R) phi_s(rho-R))] / rho.
// Walls (cylinder, plate, hole tube, shutter) are blurred planar edges. Ring
// artifacts, splashes, drift and noise are added last; noise is a hash of the
// voxel index and the seed, so thread count and slab size never change a byte.
#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "phantom/geometry.hpp"
#include "phantom/random.hpp"
#include "tomodem/error.hpp"
#include "tomodem/phantom.hpp"

namespace tomodem {
namespace {

using namespace phantom_detail;

constexpr double kSqrt2 = std::numbers::sqrt2;
const double kInvSqrt2Pi = 1.0 / std::sqrt(2.0 * std::numbers::pi);

// Inverse normal CDF (Acklam's rational approximation, |rel err| < 1.2e-9).
double inverse_normal_cdf(double p) {
    static const double a[] = {-3.969683028665376e+01, 2.209460984245205e+02, -2.759285104469687e+02,
                               1.383577518672690e+02,  -3.066479806614716e+01, 2.506628277459239e+00};
    static const double b[] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                               6.680131188771972e+01,  -1.328068155288572e+01};
    static const double c[] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                               -2.549732539343734e+00, 4.374664141464968e+00,  2.938163982698783e+00};
    static const double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                               3.754408661907416e+00};
    const double pl = 0.02425;
    if (p < pl) {
        const double q = std::sqrt(-2 * std::log(p));
        return (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
               ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
    }
    if (p > 1 - pl) {
        const double q = std::sqrt(-2 * std::log(1 - p));
        return -(((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
               ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
    }
    const double q = p - 0.5, r = q * q;
    return (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
           (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1);
}

// Standard normal deviates from 64 hash bits: a 2^16-node quantile table,
// linearly interpolated (tails clipped beyond about 4.4 sigma).
class NormalTable {
public:
    NormalTable() : nodes_(kNodes) {
        for (int i = 0; i < kNodes; ++i) nodes_[i] = static_cast<float>(inverse_normal_cdf((i + 0.5) / kNodes));
    }
    float operator()(std::uint64_t h) const {
        const double t = static_cast<double>(h >> 11) * 0x1.0p-53 * kNodes - 0.5;
        const int i = std::clamp(static_cast<int>(std::floor(t)), 0, kNodes - 2);
        const double f = std::clamp(t - i, 0.0, 1.0);
        return static_cast<float>(nodes_[i] + f * (nodes_[i + 1] - nodes_[i]));
    }

private:
    static constexpr int kNodes = 1 << 16;
    std::vector<float> nodes_;
};

const NormalTable& normal_table() {
    static const NormalTable table;
    return table;
}

// A blurred ball (a bead, an ellipsoid mapped to its sphere, or a bubble).
struct Ball {
    Vec3 c;
    double r = 0;
    double sign = 1;          // +1 glass, -1 air bubble inside glass
    bool mapped = false;      // ellipsoid: x' = M (x - c)
    std::array<double, 9> m{};
    double bound = 0;         // no influence beyond this distance from c
    double inner = 0;         // fully inside (f = 1, lap = 0) within this mapped distance
};

struct Splash {
    Vec3 c;
    double s = 0, amp = 0, bound = 0;
};

struct Ring {
    double radius = 0, width = 0, amp = 0, zc = 0, half = 0;
};

class Renderer {
public:
    Renderer(const PhantomScene& scene, const RenderParams& p, std::uint64_t seed)
        : sc_(scene), p_(p), geo_(scene.container), seed_(seed) {
        const Spacing& h = scene.spacing;
        const double box = p.partial_volume ? (h.x * h.x + h.y * h.y + h.z * h.z) / 3.0 / 12.0 : 0.0;
        sigma_ = std::sqrt(p.psf_sigma_um * p.psf_sigma_um + box);
        cut_ = 5.0 * sigma_;
        // fringe_gray is the fringe's peak at a flat edge blurred by the PSF
        // alone, where max |lap| = e^-1/2 / (psf^2 sqrt(2 pi)); averaging over
        // the voxel box (sigma_ > psf) then lowers it, as in a coarser scan.
        fringe_coeff_ = -p.fringe_gray * p.psf_sigma_um * p.psf_sigma_um * std::sqrt(2.0 * std::numbers::pi) *
                        std::exp(0.5);
        for (const auto& b : scene.beads) add_bead(b);
        height_um_ = static_cast<double>(scene.dims.nz) * h.z;
        rot_x_ = 0.5 * static_cast<double>(scene.dims.nx) * h.x;
        rot_y_ = 0.5 * static_cast<double>(scene.dims.ny) * h.y;
        make_rings();
        make_splashes();
        (void)normal_table();
    }

    void render(std::size_t k0, std::size_t count, std::uint8_t* out) const {
        const auto& d = sc_.dims;
        std::vector<int> balls, splashes;
        std::vector<float> ring_lut;
        for (std::size_t kk = 0; kk < count; ++kk) {
            const std::size_t k = k0 + kk;
            const double z = (static_cast<double>(k) + 0.5) * sc_.spacing.z;
            balls.clear();
            for (std::size_t b = 0; b < balls_.size(); ++b)
                if (std::abs(z - balls_[b].c[2]) < balls_[b].bound) balls.push_back(static_cast<int>(b));
            splashes.clear();
            for (std::size_t s = 0; s < splashes_.size(); ++s)
                if (std::abs(z - splashes_[s].c[2]) < splashes_[s].bound) splashes.push_back(static_cast<int>(s));
            ring_table(z, ring_lut);
            std::uint8_t* slice = out + kk * d.slice();
#pragma omp parallel
            {
                std::vector<double> cov(d.nx), lap(d.nx), extra(d.nx);
#pragma omp for schedule(dynamic, 8)
                for (long j = 0; j < static_cast<long>(d.ny); ++j) {
                    render_row(static_cast<std::size_t>(j), k, z, balls, splashes, ring_lut, cov, lap, extra,
                               slice + static_cast<std::size_t>(j) * d.nx);
                }
            }
        }
    }

private:
    // Phi_s(t) and phi_s(t) of the blur.
    double cdf(double t) const { return 0.5 * std::erfc(-t / (sigma_ * kSqrt2)); }
    double pdf(double t) const {
        const double u = t / sigma_;
        return std::exp(-0.5 * u * u) * kInvSqrt2Pi / sigma_;
    }
    double edge(double t) const {  // blurred step: 1 for t >> 0
        if (sigma_ <= 0) return t > 0 ? 1.0 : (t == 0 ? 0.5 : 0.0);
        if (t > cut_) return 1.0;
        if (t < -cut_) return 0.0;
        return cdf(t);
    }

    void add_bead(const PhantomBead& pb) {
        Ball b;
        b.c = pb.bead.centre_um;
        b.r = pb.bead.radius_um;
        if (pb.bead.shape == "ellipsoid") {
            // x' = diag(r / a_k) R^T (x - c): the ellipsoid becomes its
            // volume-equivalent sphere (det = 1).
            b.mapped = true;
            for (int k = 0; k < 3; ++k)
                for (int i = 0; i < 3; ++i) b.m[3 * k + i] = pb.rotation[3 * i + k] * b.r / pb.semi_axes_um[k];
            const double amax = std::max({pb.semi_axes_um[0], pb.semi_axes_um[1], pb.semi_axes_um[2]});
            const double amin = std::min({pb.semi_axes_um[0], pb.semi_axes_um[1], pb.semi_axes_um[2]});
            b.bound = (b.r + cut_) * amax / b.r + 1e-9;
            b.inner = std::max(0.0, b.r - cut_);
            (void)amin;
        } else {
            b.bound = b.r + cut_ + 1e-9;
            b.inner = std::max(0.0, b.r - cut_);
        }
        balls_.push_back(b);
        if (pb.bubble_radius_um > 0) {
            Ball h;
            h.c = pb.bubble_centre_um;
            h.r = pb.bubble_radius_um;
            h.sign = -1;
            h.bound = h.r + cut_ + 1e-9;
            h.inner = std::max(0.0, h.r - cut_);
            balls_.push_back(h);
        }
    }

    void make_rings() {
        Rng rng(hash2(seed_, 0x72696e67));  // "ring"
        const double rmax = std::hypot(rot_x_, rot_y_);
        for (int i = 0; i < p_.ring_count; ++i) {
            Ring g;
            g.radius = rmax * rng.uniform();
            g.width = rng.uniform(p_.ring_width_min_um, p_.ring_width_max_um);
            g.amp = p_.ring_gray * rng.uniform(0.3, 1.0) * (rng.uniform() < 0.5 ? -1.0 : 1.0);
            g.zc = height_um_ * rng.uniform();
            g.half = height_um_ * rng.uniform(0.1, 0.6);
            rings_.push_back(g);
        }
        ring_bin_ = 0.25 * std::min(sc_.spacing.x, sc_.spacing.y);
        ring_bins_ = static_cast<std::size_t>(rmax / ring_bin_) + 4;
    }

    void make_splashes() {
        Rng rng(hash2(seed_, 0x73706c61));  // "spla"
        const auto& d = sc_.dims;
        const double w = static_cast<double>(d.nx) * sc_.spacing.x, h = static_cast<double>(d.ny) * sc_.spacing.y;
        const double mm3 = w * h * height_um_ * 1e-9;
        const long n = std::lround(p_.splash_per_mm3 * mm3);
        for (long i = 0; i < n; ++i) {
            Splash s;
            s.c = {w * rng.uniform(), h * rng.uniform(), height_um_ * rng.uniform()};
            s.s = rng.uniform(p_.splash_radius_min_um, p_.splash_radius_max_um);
            s.amp = p_.splash_gray * rng.uniform(0.5, 1.0);
            s.bound = 3.5 * s.s;
            if (s.amp != 0 && s.s > 0) splashes_.push_back(s);
        }
    }

    // Ring profile of one slice as a radial lookup table.
    void ring_table(double z, std::vector<float>& lut) const {
        lut.assign(ring_bins_, 0.0f);
        for (const auto& g : rings_) {
            const double dz = std::abs(z - g.zc);
            if (dz >= g.half || g.width <= 0) continue;
            const double a = g.amp * 0.5 * (1.0 + std::cos(std::numbers::pi * dz / g.half));
            const long b0 = std::max(0L, static_cast<long>((g.radius - 4 * g.width) / ring_bin_));
            const long b1 = std::min(static_cast<long>(ring_bins_) - 1, static_cast<long>((g.radius + 4 * g.width) / ring_bin_) + 1);
            for (long b = b0; b <= b1; ++b) {
                const double t = (b * ring_bin_ - g.radius) / g.width;
                lut[b] += static_cast<float>(a * std::exp(-0.5 * t * t));
            }
        }
    }

    // Blurred ball value and Laplacian at mapped distance rho.
    void ball_profile(double rho, double r, double& f, double& l) const {
        if (sigma_ <= 0) {
            f = rho < r ? 1.0 : (rho == r ? 0.5 : 0.0);
            l = 0;
            return;
        }
        rho = std::max(rho, 1e-3 * sigma_);
        const double pp = pdf(rho + r), pm = pdf(rho - r);
        f = cdf(rho + r) - cdf(rho - r) + sigma_ * sigma_ / rho * (pp - pm);
        l = (pp - pm + r / (sigma_ * sigma_) * ((rho + r) * pp + (rho - r) * pm)) / rho;
    }

    void render_row(std::size_t j, std::size_t k, double z, const std::vector<int>& balls,
                    const std::vector<int>& splashes, const std::vector<float>& ring_lut, std::vector<double>& cov,
                    std::vector<double>& lap, std::vector<double>& extra, std::uint8_t* out) const {
        const auto& d = sc_.dims;
        const double sx = sc_.spacing.x;
        const double y = (static_cast<double>(j) + 0.5) * sc_.spacing.y;
        std::fill(cov.begin(), cov.end(), 0.0);
        std::fill(lap.begin(), lap.end(), 0.0);
        std::fill(extra.begin(), extra.end(), 0.0);
        const long nx = static_cast<long>(d.nx);
        auto x_range = [&](double cx, double half, long& i0, long& i1) {
            i0 = std::max(0L, static_cast<long>(std::ceil((cx - half) / sx - 0.5)));
            i1 = std::min(nx - 1, static_cast<long>(std::floor((cx + half) / sx - 0.5)));
        };
        for (int bi : balls) {
            const Ball& b = balls_[bi];
            const double dy = y - b.c[1], dz = z - b.c[2];
            const double q2 = dy * dy + dz * dz;
            if (q2 >= b.bound * b.bound) continue;
            long i0, i1;
            x_range(b.c[0], std::sqrt(b.bound * b.bound - q2), i0, i1);
            long in0 = 1, in1 = 0;  // voxels surely inside (spheres only)
            if (!b.mapped && q2 < b.inner * b.inner) x_range(b.c[0], std::sqrt(b.inner * b.inner - q2), in0, in1);
            for (long i = i0; i <= i1; ++i) {
                if (i >= in0 && i <= in1) {
                    cov[i] += b.sign;
                    continue;
                }
                const double dx = (static_cast<double>(i) + 0.5) * sx - b.c[0];
                double rho;
                if (b.mapped) {
                    const auto& m = b.m;
                    const double u0 = m[0] * dx + m[1] * dy + m[2] * dz;
                    const double u1 = m[3] * dx + m[4] * dy + m[5] * dz;
                    const double u2 = m[6] * dx + m[7] * dy + m[8] * dz;
                    rho = std::sqrt(u0 * u0 + u1 * u1 + u2 * u2);
                } else {
                    rho = std::sqrt(dx * dx + q2);
                }
                if (rho <= b.inner) {
                    cov[i] += b.sign;
                    continue;
                }
                if (rho >= b.r + cut_) continue;
                double f, l;
                ball_profile(rho, b.r, f, l);
                cov[i] += b.sign * f;
                lap[i] += b.sign * l;
            }
        }
        for (int si : splashes) {
            const Splash& s = splashes_[si];
            const double dy = y - s.c[1], dz = z - s.c[2];
            const double q2 = dy * dy + dz * dz;
            if (q2 >= s.bound * s.bound) continue;
            long i0, i1;
            x_range(s.c[0], std::sqrt(s.bound * s.bound - q2), i0, i1);
            for (long i = i0; i <= i1; ++i) {
                const double dx = (static_cast<double>(i) + 0.5) * sx - s.c[0];
                extra[i] += s.amp * std::exp(-0.5 * (dx * dx + q2) / (s.s * s.s));
            }
        }

        const RenderParams& p = p_;
        const double dglass = p.glass_gray - p.void_gray;
        const double drift = p.drift_gray_per_mm * (z - 0.5 * height_um_) * 1e-3;
        const double R = geo_.radius, T = sc_.wall_thickness_um, c = geo_.hole_depth, ts = sc_.shutter_thickness_um;
        const double hr = geo_.hole_radius;
        const auto& table = normal_table();
        const std::uint64_t row_index = (static_cast<std::uint64_t>(k) * d.ny + j) * d.nx;
        const double dyr = y - rot_y_;
        for (long i = 0; i < nx; ++i) {
            const Vec3 pt = {(static_cast<double>(i) + 0.5) * sx, y, z};
            double g = p.void_gray + dglass * cov[i] + fringe_coeff_ * lap[i] + extra[i] + drift;
            // Container: BN wall, bottom plate with the hole tube, paper shutter.
            const double rc = geo_.axis_distance(pt);
            const double wall = edge(rc - R) - edge(rc - R - T);
            g += (p.wall_gray - p.void_gray) * wall;
            const double u = geo_.height(pt);
            if (u < cut_ && u > -c - ts - cut_) {
                const double inside = edge(R - rc);
                const double a = geo_.tube_distance(pt) - hr;
                const double plate = edge(-u) * edge(u + c) * edge(a) * inside;
                const double shutter = (edge(u + c + ts) - edge(u + c)) * inside;
                g += (p.plate_gray - p.void_gray) * plate + (p.shutter_gray - p.void_gray) * shutter;
            }
            if (!rings_.empty()) {
                const double dxr = pt[0] - rot_x_;
                const double t = std::sqrt(dxr * dxr + dyr * dyr) / ring_bin_;
                const std::size_t b = static_cast<std::size_t>(t);
                if (b + 1 < ring_lut.size()) {
                    const double f = t - static_cast<double>(b);
                    g += ring_lut[b] + f * (ring_lut[b + 1] - ring_lut[b]);
                }
            }
            if (p.noise_sigma_gray > 0) g += p.noise_sigma_gray * table(hash2(seed_, row_index + static_cast<std::uint64_t>(i)));
            out[i] = static_cast<std::uint8_t>(std::clamp(std::floor(g + 0.5), 0.0, 255.0));
        }
    }

    const PhantomScene& sc_;
    RenderParams p_;
    ContainerGeometry geo_;
    std::uint64_t seed_;
    double sigma_ = 0, cut_ = 0, fringe_coeff_ = 0;
    double height_um_ = 0, rot_x_ = 0, rot_y_ = 0;
    double ring_bin_ = 1;
    std::size_t ring_bins_ = 0;
    std::vector<Ball> balls_;
    std::vector<Splash> splashes_;
    std::vector<Ring> rings_;
};

}  // namespace

void render_slab(const PhantomScene& scene, const RenderParams& r, std::uint64_t noise_seed, std::size_t k0,
                 std::size_t count, std::uint8_t* out) {
    if (k0 + count > scene.dims.nz) {
        throw InvalidInput("render_slab: slices " + std::to_string(k0) + ".." + std::to_string(k0 + count) +
                           " beyond the " + std::to_string(scene.dims.nz) + " of the phantom");
    }
    Renderer(scene, r, noise_seed).render(k0, count, out);
}

Volume<std::uint8_t> render_volume(const PhantomScene& scene, const RenderParams& r, std::uint64_t noise_seed) {
    Volume<std::uint8_t> v(scene.dims, scene.spacing);
    Renderer(scene, r, noise_seed).render(0, scene.dims.nz, v.data());
    return v;
}

void write_phantom_tiff(const std::string& path, const PhantomScene& scene, const RenderParams& r,
                        std::uint64_t noise_seed, const Progress& progress) {
    const Renderer renderer(scene, r, noise_seed);
    const std::size_t nz = scene.dims.nz;
    const std::size_t slab = std::clamp<std::size_t>((64u << 20) / std::max<std::size_t>(1, scene.dims.slice()), 1, 64);
    std::vector<std::uint8_t> buf(slab * scene.dims.slice());
    TiffStackWriter writer(path, scene.dims, VoxelType::U8, scene.spacing);
    for (std::size_t k0 = 0; k0 < nz; k0 += slab) {
        const std::size_t n = std::min(slab, nz - k0);
        renderer.render(k0, n, buf.data());
        writer.write_slices(buf.data(), n);
        progress.report(static_cast<double>(k0 + n) / static_cast<double>(nz));
    }
    writer.finish();
}

}  // namespace tomodem
