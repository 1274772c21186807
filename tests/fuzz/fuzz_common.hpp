// Shared by the libFuzzer targets: the one rule every reader must keep is that
// bad bytes end in a tomodem::Error (or a clean result), never a crash, a
// sanitizer report, an uncaught std:: exception or an unbounded allocation.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "tomodem/error.hpp"

namespace tomodem::fuzz {

// A private scratch file for readers that take a path; one per process, so
// parallel fuzzer jobs (-jobs=N) never share one.
inline std::string scratch_path(const char* suffix) {
    const char* dir = std::getenv("TMPDIR");
    return std::string(dir && *dir ? dir : "/tmp") + "/tomodem_fuzz_" + std::to_string(::getpid()) + suffix;
}

inline void write_scratch(const std::string& path, const uint8_t* data, size_t size) {
    FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) std::abort();  // the fuzzer's own environment is broken, not the input
    if (size && std::fwrite(data, 1, size, f) != size) std::abort();
    std::fclose(f);
}

// Runs body; a tomodem::Error is the expected answer to bad input. Anything
// else (std::out_of_range, std::bad_alloc from an absurd header, ...) escapes
// and libFuzzer reports it as a crash.
template <class F>
void expect_clean(F&& body) {
    try {
        body();
    } catch (const tomodem::Error&) {
    }
}

}  // namespace tomodem::fuzz
