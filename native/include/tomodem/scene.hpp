// A simulation scene: beads, container, material, gravity, step and phases
// (CONTRACT.md, "Scene"). Read and written by io (scene_json.cpp); run by dem.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "tomodem/beads.hpp"
#include "tomodem/container.hpp"

namespace tomodem {

struct Material {
    double density_kg_m3 = 2500.0;
    double restitution = 0.0011;             // normal e_n
    double contact_time_s = 0.0007;          // normal t_n
    double friction = 0.95;                  // Coulomb mu
    double tangential_restitution = -1.0;    // < 0: default (docs/dem.md)
    double tangential_contact_time_s = -1.0; // < 0: default (docs/dem.md)
};

enum class HoleState { Closed, Open };

struct Phase {
    std::string name;
    double duration_s = 0.0;
    HoleState hole = HoleState::Closed;
};

struct Scene {
    BeadList beads;
    Container container;
    Material material;
    std::array<double, 3> gravity_m_s2{0.0, 0.0, -9.81};
    double time_step_s = 1e-5;
    std::vector<Phase> phases;
    double snapshot_every_s = 0.01;
    std::uint64_t seed = 1;
    std::string beads_csv;       // as written in the file (relative to it)
    std::string container_json;  // empty when the container is inline
    // Added by dem (docs/dem.md): run even with a step above the largest
    // stable one (scene key "allow_large_time_step"), and the Table II preset
    // the scene was made from (key "preset", informational).
    bool allow_large_time_step = false;
    std::string preset;
};

// Reads a scene file; beads_csv / container_json are resolved relative to it.
// Errors name the file and the key.
Scene read_scene_json(const std::string& path);
void write_scene_json(const std::string& path, const Scene& scene);

}  // namespace tomodem
