// tomodem distance-map: binary stage image -> exact Euclidean distance map (um).
#include "command.hpp"
#include "progress_bar.hpp"
#include "tomodem/distance.hpp"

namespace tomodem::cli {
namespace {

int run_distance_map(Args& a) {
    const std::string in = a.positional(0, "BINARY.tif");
    const std::string out = a.required("out");
    const auto voxel = a.triple("voxel-um");
    a.finish(1);
    Volume<uint8_t> b = read_tiff_as<uint8_t>(in);
    if (voxel) b.set_spacing(Spacing{(*voxel)[0], (*voxel)[1], (*voxel)[2]});
    write_tiff(out, distance_map(b, Progress(terminal_progress(), "distance map")));
    return 0;
}

const CommandRegistration reg({
    "distance-map",
    "binary stage image -> exact Euclidean distance map (um, 32-bit float)",
    R"(usage: tomodem distance-map BINARY.tif --out DISTANCE.tif [--voxel-um S|SX,SY,SZ]

For every glass voxel (non-zero) the distance in micrometres from its centre to
the nearest air voxel centre; air is 0. Exact (Felzenszwalb-Huttenlocher lower
envelope), anisotropic voxels, threaded, deterministic.)",
    run_distance_map,
});

}  // namespace
}  // namespace tomodem::cli
