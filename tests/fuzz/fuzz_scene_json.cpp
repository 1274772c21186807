// libFuzzer target: the scene JSON reader (tomodem::read_scene_json) on a file
// holding the fuzz input. The scene may name "beads.csv" and "container.json"
// beside it; a valid pair is written there once so the fuzzer also reaches the
// checks that run after the referenced files have been read.
#include <filesystem>

#include "fuzz_common.hpp"
#include "tomodem/io.hpp"
#include "tomodem/scene.hpp"

namespace {

const std::string& scene_dir() {
    static const std::string dir = [] {
        const std::string d = tomodem::fuzz::scratch_path("_scene");
        std::filesystem::create_directories(d);
        const std::string beads = "id,x_um,y_um,z_um,r_um,status\n1,0,0,500,250,auto\n2,600,0,500,250,auto\n";
        const std::string container =
            "{\"axis_point_um\":[0,0,0],\"axis_dir\":[0,0,1],\"radius_um\":3000,"
            "\"bottom_point_um\":[0,0,0],\"bottom_normal\":[0,0,1],\"hole_radius_um\":750,\"hole_depth_um\":1000}";
        tomodem::fuzz::write_scratch(d + "/beads.csv", reinterpret_cast<const uint8_t*>(beads.data()), beads.size());
        tomodem::fuzz::write_scratch(d + "/container.json", reinterpret_cast<const uint8_t*>(container.data()),
                                     container.size());
        return d;
    }();
    return dir;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string path = scene_dir() + "/scene.json";
    tomodem::fuzz::write_scratch(path, data, size);
    tomodem::fuzz::expect_clean([&] { (void)tomodem::read_scene_json(path); });
    return 0;
}
