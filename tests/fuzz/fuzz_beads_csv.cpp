// libFuzzer target: the bead CSV reader (tomodem::parse_beads_csv) on arbitrary
// text. A file accepted must satisfy the contract's invariants: positive finite
// radii, finite centres, unique positive ids.
#include <cmath>
#include <set>

#include "fuzz_common.hpp"
#include "tomodem/io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    tomodem::fuzz::expect_clean([&] {
        const tomodem::BeadList beads = tomodem::parse_beads_csv(text, "fuzz.csv");
        std::set<long long> ids;
        for (const auto& b : beads) {
            if (!(b.radius_um > 0.0) || !std::isfinite(b.radius_um) || !std::isfinite(b.centre_um[0]) || !std::isfinite(b.centre_um[1]) ||
                !std::isfinite(b.centre_um[2]))
                std::abort();
            if (b.id <= 0 || !ids.insert(static_cast<long long>(b.id)).second) std::abort();
        }
        // What was read writes back and reads again to the same beads.
        const tomodem::BeadList again = tomodem::parse_beads_csv(tomodem::format_beads_csv(beads), "again.csv");
        if (again.size() != beads.size()) std::abort();
    });
    return 0;
}
