#include "tomodem/dem_presets.hpp"
#include "tomodem/error.hpp"

namespace tomodem {

const std::vector<ScenePreset>& scene_presets() {
    static const std::vector<ScenePreset> table = {
        {"S3_1", 1041, 750, 0.0011, 7e-4, 0.95},    {"S3_2", 1045, 750, 0.0011, 7e-4, 0.95},
        {"S3_3", 1030, 750, 0.0011, 7e-4, 0.95},    {"S4_5", 1105, 1000, 0.001, 4e-4, 0.95},
        {"S3b_1", 1950, 750, 0.0011, 7e-4, 0.95},   {"S3b_3", 1889, 750, 0.0011, 7e-4, 0.95},
        {"S4b_1", 1911, 1000, 0.0011, 7e-4, 0.95},  {"S4b_2", 1950, 1000, 0.0011, 7e-4, 0.95},
        {"S4b_3_a", 1899, 1000, 0.0011, 7e-4, 0.95}, {"S4b_3_b", 1899, 1000, 0.0011, 7e-4, 1.35},
    };
    return table;
}

const ScenePreset& scene_preset(const std::string& name) {
    std::string known;
    for (const ScenePreset& p : scene_presets()) {
        if (p.name == name) return p;
        known += (known.empty() ? "" : ", ") + p.name;
    }
    throw InvalidInput("unknown scene preset '" + name + "' (known: " + known + ")");
}

Scene preset_scene(BeadList beads, Container container, const ScenePreset& preset) {
    Scene s;
    s.beads = std::move(beads);
    container.hole_radius_um = preset.hole_radius_um;
    if (container.hole_depth_um <= 0.0) container.hole_depth_um = 1000.0;
    s.container = std::move(container);
    s.material.density_kg_m3 = 2500.0;
    s.material.restitution = preset.restitution;
    s.material.contact_time_s = preset.contact_time_s;
    s.material.friction = preset.friction;
    s.gravity_m_s2 = {0.0, 0.0, -9.81};
    s.time_step_s = 1e-5;
    s.phases = {{"settle", 0.07, HoleState::Closed}, {"open", 0.23, HoleState::Open}};
    s.snapshot_every_s = 0.01;
    s.seed = 1;
    s.preset = preset.name;
    return s;
}

}  // namespace tomodem
