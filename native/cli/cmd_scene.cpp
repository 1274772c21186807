// tomodem scene BEADS.csv CONTAINER.json --preset NAME --out SCENE.json: a
// scene of the paper's protocol (Table II presets, CONTRACT.md).
#include <cstdio>
#include <filesystem>

#include "command.hpp"
#include "tomodem/dem.hpp"
#include "tomodem/error.hpp"
#include "tomodem/dem_presets.hpp"
#include "tomodem/io.hpp"
#include "tomodem/scene.hpp"

namespace tomodem::cli {
namespace {

int run_scene(Args& args) {
    namespace fs = std::filesystem;
    const std::string beads_path = args.positional(0, "BEADS.csv");
    const std::string container_path = args.positional(1, "CONTAINER.json");
    const std::string preset_name = args.required("preset");
    const std::string out = args.required("out");
    const auto seed = args.integer("seed");
    const auto depth = args.number("hole-depth-um");
    const bool keep_hole = args.flag("keep-hole");
    args.finish(2);
    const ScenePreset& preset = scene_preset(preset_name);
    Container c = read_container_json(container_path);
    const double fitted_hole = c.hole_radius_um;
    if (depth) {
        if (*depth <= 0) throw InvalidInput("--hole-depth-um: must be positive");
        c.hole_depth_um = *depth;
    }
    Scene s = preset_scene(read_beads_csv(beads_path), c, preset);
    if (keep_hole) s.container.hole_radius_um = fitted_hole;
    if (seed) {
        if (*seed < 0) throw InvalidInput("--seed: must be >= 0");
        s.seed = static_cast<std::uint64_t>(*seed);
    }
    validate_scene(s);  // a bead outside the container is refused now, with its id
    const fs::path out_dir = fs::absolute(fs::path(out)).parent_path();
    s.beads_csv = fs::relative(fs::absolute(beads_path), out_dir).string();
    write_scene_json(out, s);
    std::printf("%s: preset %s, %zu beads (Table II: %d), hole radius %.4g um, e_n %.4g, t_n %.4g s, mu %.4g\n",
                out.c_str(), preset.name.c_str(), s.beads.size(), preset.n_beads, s.container.hole_radius_um,
                preset.restitution, preset.contact_time_s, preset.friction);
    return 0;
}

std::string usage() {
    std::string names;
    for (const auto& p : scene_presets()) names += (names.empty() ? "" : ", ") + p.name;
    return "usage: tomodem scene BEADS.csv CONTAINER.json --preset NAME --out SCENE.json\n"
           "                     [--seed N] [--hole-depth-um C] [--keep-hole]\n\n"
           "Writes a scene of the paper's protocol (Tsukahara et al. 2008, Table II): the preset's\n"
           "e_n, t_n, friction and hole radius, glass 2500 kg/m3, dt 10 us, 'settle' 0.07 s with\n"
           "the hole closed, then 'open' 0.23 s. The container is written inline; beads_csv is\n"
           "relative to SCENE.json. A container without hole depth gets the paper's 1.0 mm tube.\n\n"
           "  --preset NAME      one of " + names + "\n"
           "  --seed N           scene seed (default 1)\n"
           "  --hole-depth-um C  hole tube length (default: the container's, else 1000)\n"
           "  --keep-hole        keep the container's hole radius instead of the preset's";
}

const CommandRegistration reg({"scene", "a DEM scene from beads + container with a Table II preset", usage(),
                               run_scene});

}  // namespace
}  // namespace tomodem::cli
