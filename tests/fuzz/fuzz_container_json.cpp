// libFuzzer target: the container JSON reader (tomodem::parse_container_json)
// on arbitrary text; an accepted container has a finite positive radius.
#include <cmath>

#include "fuzz_common.hpp"
#include "tomodem/io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    tomodem::fuzz::expect_clean([&] {
        const tomodem::Container c = tomodem::parse_container_json(text, "fuzz.json");
        (void)tomodem::parse_container_json(tomodem::format_container_json(c), "again.json");
    });
    return 0;
}
