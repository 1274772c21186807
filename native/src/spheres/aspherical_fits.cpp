// Aspherical beads told by their refined fit (tomodem/spheres.hpp).
#include <vector>

#include "core/rank_value.hpp"
#include "tomodem/spheres.hpp"

namespace tomodem {

std::size_t flag_aspherical_fits(BeadList& beads, double voxel_um, double min_radius_voxels, double ratio) {
    // Bead::quality = 1 / (1 + rms / contrast) of the refinement; <= 0: not refined.
    auto misfit = [](const Bead& b) { return 1.0 / b.quality - 1.0; };
    std::vector<double> m;
    for (const Bead& b : beads)
        if (b.quality > 0) m.push_back(misfit(b));
    if (m.size() < 8) return 0;  // too few beads for a median misfit
    const double median = rank_value<16>(m.data(), m.size(), m.size() / 2);
    std::size_t n = 0;
    for (Bead& b : beads) {
        if (b.status != BeadStatus::Auto || b.quality <= 0 || b.radius_um < min_radius_voxels * voxel_um) continue;
        if (misfit(b) > ratio * median) {
            b.status = BeadStatus::Flagged;
            b.flag_reason = "aspherical";
            ++n;
        }
    }
    return n;
}

}  // namespace tomodem
