// Table II of Tsukahara et al., Phys. Rev. E 77, 061306 (2008) as scene
// presets (CONTRACT.md, `./tomodem scene`): every simulation uses dt 10 us,
// settles 0.07 s with the hole closed, then runs open until 0.3 s.
//     Scene s = tomodem::preset_scene(beads, container, tomodem::scene_preset("S4_5"));
#pragma once

#include <string>
#include <vector>

#include "tomodem/scene.hpp"

namespace tomodem {

struct ScenePreset {
    std::string name;
    int n_beads;            // as in Table II (informational: the scene keeps the beads given)
    double hole_radius_um;
    double restitution;     // e_n
    double contact_time_s;  // t_n
    double friction;        // mu
};

const std::vector<ScenePreset>& scene_presets();
// Throws InvalidInput naming the preset and listing the known ones.
const ScenePreset& scene_preset(const std::string& name);

// A scene of the paper's protocol: the preset's material and hole radius,
// glass density 2500 kg/m3, gravity -z, dt 10 us, "settle" 0.07 s closed then
// "open" 0.23 s, a snapshot every 10 ms. The container keeps its geometry;
// its hole_depth_um, when 0, becomes the paper's 1.0 mm hole tube.
Scene preset_scene(BeadList beads, Container container, const ScenePreset& preset);

}  // namespace tomodem
