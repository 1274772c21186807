// libFuzzer target: the LIGGGHTS/LAMMPS dump reader (tomodem::parse_liggghts_dump)
// on arbitrary text; an accepted frame holds beads with finite positive radii.
#include <cmath>
#include <sstream>

#include "fuzz_common.hpp"
#include "tomodem/liggghts.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
    tomodem::fuzz::expect_clean([&] {
        const tomodem::LiggghtsDumpFrame f = tomodem::parse_liggghts_dump(in, "fuzz.dump");
        for (const auto& b : f.beads)
            if (!(b.radius_um > 0.0) || !std::isfinite(b.radius_um)) std::abort();
    });
    return 0;
}
