// The glass of an aspherical bead measured on the gray image
// (tomodem/spheres.hpp). A sphere fitted to an ellipsoid's edge is not its
// volume-equivalent sphere (the paper size's 3 ellipsoids came out 15-21 um
// small) and its centre is ill-posed: the fit has two minima along the long
// axis (one ellipsoid landed 1.7, 5.2 or 9.3 um off as the neighbours' model
// changed). The glass fraction of a voxel, (v - b_out) / (b_in - b_out), is
// linear in the gray value, so its sum over a region holding the bead is
// the bead's volume without bias from the noise (a fraction clipped to
// [0, 1] would be biased where the noise, about one contrast a voxel, is),
// the blur (which conserves it) or the phase-contrast fringe (a Laplacian,
// which integrates to zero); its first moment is the centroid.
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>

#include "tomodem/eigen.hpp"
#include "tomodem/spheres.hpp"

namespace tomodem {

GlassVolume glass_volume(const Volume<float>& block, const std::array<std::size_t, 3>& origin, const Bead& bead,
                         const EdgeLevels& edge, double reach_um, const BeadList& neighbours,
                         const std::vector<EdgeLevels>& neighbour_edges,
                         const std::function<bool(double, double, double)>& cut) {
    GlassVolume g;
    const Spacing sp = block.spacing();
    if (!(edge.interior > edge.exterior) || !(reach_um > 0) || block.size() == 0) return g;
    const double cell = sp.x * sp.y * sp.z, voxel = std::min({sp.x, sp.y, sp.z});
    // The neighbours' blurred glass fraction at every voxel within the reach
    // and not cut, once for the three passes below (NaN: not visited).
    Volume<float> others_at(block.dims(), sp, std::numeric_limits<float>::quiet_NaN());
    for (std::size_t k = 0; k < block.nz(); ++k) {
        const double z = (double(origin[2] + k) + 0.5) * sp.z;
        for (std::size_t j = 0; j < block.ny(); ++j) {
            const double y = (double(origin[1] + j) + 0.5) * sp.y;
            for (std::size_t i = 0; i < block.nx(); ++i) {
                const double x = (double(origin[0] + i) + 0.5) * sp.x;
                const double dx = x - bead.centre_um[0], dy = y - bead.centre_um[1], dz = z - bead.centre_um[2];
                if (dx * dx + dy * dy + dz * dz > reach_um * reach_um) continue;
                if (cut && cut(x, y, z)) {
                    ++g.cut;
                    continue;
                }
                double others = 0;
                for (std::size_t n = 0; n < neighbours.size(); ++n) {
                    const Bead& o = neighbours[n];
                    const double rho = std::hypot(x - o.centre_um[0], y - o.centre_um[1], z - o.centre_um[2]);
                    const double s = neighbour_edges[n].blur_um > 0 ? neighbour_edges[n].blur_um : edge.blur_um;
                    if (rho < o.radius_um + 5.0 * s) others += blurred_ball(rho, o.radius_um, s);
                }
                others_at(i, j, k) = static_cast<float>(others);
            }
        }
    }
    // Calls visit(r, v, others) for every voxel within the reach and not
    // cut: r its position from the bead's centre, v its gray value, others
    // the neighbours' glass fraction there.
    auto each_voxel = [&](auto visit) {
        for (std::size_t k = 0; k < block.nz(); ++k) {
            const double z = (double(origin[2] + k) + 0.5) * sp.z;
            for (std::size_t j = 0; j < block.ny(); ++j) {
                const double y = (double(origin[1] + j) + 0.5) * sp.y;
                const float* row = block.data() + block.index(0, j, k);
                const float* oth = others_at.data() + others_at.index(0, j, k);
                for (std::size_t i = 0; i < block.nx(); ++i) {
                    if (std::isnan(oth[i])) continue;
                    const double x = (double(origin[0] + i) + 0.5) * sp.x;
                    visit(Eigen::Vector3d(x - bead.centre_um[0], y - bead.centre_um[1], z - bead.centre_um[2]),
                          double(row[i]), double(oth[i]));
                }
            }
        }
    };
    struct Sums {
        double f = 0;
        Eigen::Vector3d m1 = Eigen::Vector3d::Zero();
        Eigen::Matrix3d m2 = Eigen::Matrix3d::Zero();
        std::size_t n = 0;
        void add(const Eigen::Vector3d& r, double f_) { f += f_, m1 += f_ * r, m2 += f_ * r * r.transpose(), ++n; }
    };
    // 1. Over the ball of the reach, at the given levels: the bead's shape
    // from its second moments (a uniform ellipsoid's covariance is
    // diag(a^2, b^2, c^2) / 5).
    Sums ball;
    double contrast = edge.interior - edge.exterior;
    each_voxel([&](const Eigen::Vector3d& r, double v, double others) {
        ball.add(r, (v - edge.exterior) / contrast - others);
    });
    if (!(ball.f > 0)) return g;
    const Eigen::Vector3d c1 = ball.m1 / ball.f;
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(ball.m2 / ball.f - c1 * c1.transpose());
    if (eig.info() != Eigen::Success || !(eig.eigenvalues().minCoeff() > 0)) return g;
    const Eigen::Matrix3d axes = eig.eigenvectors();
    Eigen::Vector3d semi;
    for (int a = 0; a < 3; ++a) semi(a) = std::sqrt(5.0 * eig.eigenvalues()(a));
    // Position in the ellipsoid's frame, its semi-axes widened by w: |u| = 1 on it.
    auto frame = [&](const Eigen::Vector3d& r, double w) {
        return Eigen::Vector3d((axes.transpose() * (r - c1)).array() / (semi.array() + w));
    };
    // 2. The bead's own levels: the glass within half its semi-axes and the
    // air beyond four blur widths and a voxel of it, away from the
    // neighbours' glass (the neighbours' levels, fitted where a sphere fits,
    // differ by their noise and the drift between their heights).
    const double margin = 4.0 * edge.blur_um + voxel;
    double in_sum = 0, out_sum = 0;
    std::size_t in_n = 0, out_n = 0;
    each_voxel([&](const Eigen::Vector3d& r, double v, double others) {
        if (others > 1e-3) return;
        if (frame(r, 0.0).squaredNorm() <= 0.25) in_sum += v, ++in_n;
        else if (frame(r, margin).squaredNorm() > 1.0) out_sum += v, ++out_n;
    });
    const double interior = in_n > 1000 ? in_sum / double(in_n) : edge.interior;
    const double exterior = out_n > 1000 ? out_sum / double(out_n) : edge.exterior;
    contrast = interior - exterior;
    if (!(contrast > 0)) return g;
    // 3. The glass over that ellipsoid widened by the margin (the blurred
    // edge's glass beyond it is under 1e-4 of its own): an air level a
    // tenth of a gray off adds a quarter of the bead's volume in air to the
    // error, not the ball's one and a half.
    // The widened ellipsoid must lie clear of the cut (the container's glass).
    Sums shape;
    bool clear = true;
    for (std::size_t k = 0; k < block.nz() && clear; k += 2)
        for (std::size_t j = 0; j < block.ny() && clear; j += 2)
            for (std::size_t i = 0; i < block.nx() && clear; i += 2) {
                const double x = (double(origin[0] + i) + 0.5) * sp.x, y = (double(origin[1] + j) + 0.5) * sp.y;
                const double z = (double(origin[2] + k) + 0.5) * sp.z;
                const Eigen::Vector3d r(x - bead.centre_um[0], y - bead.centre_um[1], z - bead.centre_um[2]);
                clear = !cut || frame(r, margin).squaredNorm() > 1.0 || !cut(x, y, z);
            }
    if (!clear) return GlassVolume{};
    each_voxel([&](const Eigen::Vector3d& r, double v, double others) {
        if (frame(r, margin).squaredNorm() <= 1.0) shape.add(r, (v - exterior) / contrast - others);
    });
    if (!(shape.f > 0)) return g;
    g.voxels = shape.n;
    g.volume_um3 = shape.f * cell;
    const Eigen::Vector3d c = shape.m1 / shape.f;
    g.centroid_um = {bead.centre_um[0] + c(0), bead.centre_um[1] + c(1), bead.centre_um[2] + c(2)};
    g.radius_um = std::cbrt(3.0 * g.volume_um3 / (4.0 * std::numbers::pi));
    for (int a = 0; a < 3; ++a) g.semi_axes_um[a] = semi(a);
    g.interior = interior, g.exterior = exterior;
    return g;
}

}  // namespace tomodem
