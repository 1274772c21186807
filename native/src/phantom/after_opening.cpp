// The "after opening" state of a phantom: the poured packing run through
// TomoDEM's own DEM (dem.hpp) like the paper's experiments, Sec. IV and
// Table II: 0.07 s with the hole closed (the shutter in place), then the hole
// open until 0.3 s. Same ids; beads whose centre fell below the shutter level
// have left and are removed by the engine.
#include <string>

#include "tomodem/dem.hpp"
#include "tomodem/error.hpp"
#include "tomodem/phantom.hpp"

namespace tomodem {

namespace {

// Table II of the paper (CONTRACT.md scene presets).
Material table2_material(const std::string& preset) {
    Material m;
    m.density_kg_m3 = 2500.0;
    m.restitution = 0.0011;
    m.contact_time_s = 0.0007;
    m.friction = 0.95;
    if (preset == "S4_5") {
        m.restitution = 0.001;
        m.contact_time_s = 0.0004;
    } else if (preset == "S4b_3_b") {
        m.friction = 1.35;
    } else if (preset != "S3_1" && preset != "S3_2" && preset != "S3_3" && preset != "S3b_1" &&
               preset != "S3b_3" && preset != "S4b_1" && preset != "S4b_2" && preset != "S4b_3_a") {
        throw InvalidInput("dem_preset: unknown scene preset '" + preset + "' (S3_1 ... S4b_3_b of Table II)");
    }
    return m;
}

}  // namespace

BeadList settle_after_opening(const PhantomScene& scene, const std::string& dem_preset, std::uint64_t seed,
                              const Progress& progress) {
    Scene s;
    for (const auto& b : scene.beads) s.beads.push_back(b.bead);
    s.container = scene.container;
    s.material = table2_material(dem_preset);
    s.preset = dem_preset;
    s.time_step_s = 1e-5;
    s.phases = {{"settle", 0.07, HoleState::Closed}, {"open", 0.23, HoleState::Open}};
    s.snapshot_every_s = 0.0;
    s.seed = seed;
    return simulate(s, {}, progress).beads;
}

}  // namespace tomodem
