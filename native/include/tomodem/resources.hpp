// Resource guards (issue 10, item 5): before a step allocates a large working
// set, it asks whether the machine can hold it, and refuses with a
// ResourceLimit that says how much it needs, how much is available and which
// option makes it fit, instead of being killed by the kernel's OOM killer
// (which loses the run and, in ImageJ, the person's unsaved editing).
//
//   tomodem::check_memory(dims.count() * 4, "segment: distance map of " + path,
//                         "--downsample 2 (needs 1/8 of it)");
#pragma once

#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <string>

namespace tomodem {

// Memory this process may still use, in bytes: the smaller of the memory the
// system reports available (MemAvailable) and what is left under the
// process's address-space / data limit (RLIMIT_AS, RLIMIT_DATA) and cgroup
// memory limit, where set. The environment variable TOMODEM_MEMORY_LIMIT_MB,
// when set, caps it further (tests and shared machines use it to pretend to
// be a smaller machine).
std::uint64_t available_memory_bytes();

// Throws ResourceLimit when `bytes` exceeds available_memory_bytes():
// "<what> needs 5.1 GB, 3.2 GB available; <hint>". Does nothing otherwise.
void check_memory(std::uint64_t bytes, const std::string& what, const std::string& hint);

// a * b * ... with overflow detection: throws ResourceLimit naming `what` when
// the product does not fit in 64 bits (a header claiming absurd dimensions).
std::uint64_t checked_product(std::initializer_list<std::uint64_t> factors, const std::string& what);

// "5.1 GB", "312 MB", "12 kB": a byte count as a person reads it.
std::string format_bytes(std::uint64_t bytes);

}  // namespace tomodem
