// Resource guards: how much memory this process may still take (resources.hpp).
#include "tomodem/resources.hpp"

#include <sys/resource.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

#include "tomodem/error.hpp"

namespace tomodem {

namespace {

constexpr std::uint64_t unlimited = std::numeric_limits<std::uint64_t>::max();

// "MemAvailable:  1234 kB" from /proc/meminfo; unlimited if unreadable.
std::uint64_t meminfo_available() {
    std::ifstream in("/proc/meminfo");
    std::string key, unit;
    std::uint64_t kb = 0;
    while (in >> key >> kb) {
        std::getline(in, unit);
        if (key == "MemAvailable:") return kb * 1024;
    }
    return unlimited;
}

// This process's virtual size and data size in bytes, from /proc/self/status.
std::uint64_t status_field(const char* name) {
    std::ifstream in("/proc/self/status");
    std::string line;
    const std::string want = std::string(name) + ":";
    while (std::getline(in, line)) {
        if (line.compare(0, want.size(), want) == 0) {
            std::istringstream s(line.substr(want.size()));
            std::uint64_t kb = 0;
            s >> kb;
            return kb * 1024;
        }
    }
    return 0;
}

std::uint64_t rlimit_left(int resource, const char* used_field) {
    rlimit rl{};
    if (getrlimit(resource, &rl) != 0 || rl.rlim_cur == RLIM_INFINITY) return unlimited;
    const std::uint64_t used = status_field(used_field);
    return rl.rlim_cur > used ? rl.rlim_cur - used : 0;
}

// cgroup v2 memory.max minus memory.current (a container's limit), if any.
std::uint64_t cgroup_left() {
    std::ifstream max_in("/sys/fs/cgroup/memory.max");
    std::string max_s;
    if (!(max_in >> max_s) || max_s == "max") return unlimited;
    std::uint64_t max = 0, cur = 0;
    try {
        max = std::stoull(max_s);
    } catch (...) {
        return unlimited;
    }
    std::ifstream cur_in("/sys/fs/cgroup/memory.current");
    if (!(cur_in >> cur)) return unlimited;
    return max > cur ? max - cur : 0;
}

}  // namespace

std::uint64_t available_memory_bytes() {
    std::uint64_t a = meminfo_available();
    a = std::min(a, rlimit_left(RLIMIT_AS, "VmSize"));
    a = std::min(a, rlimit_left(RLIMIT_DATA, "VmData"));
    a = std::min(a, cgroup_left());
    if (const char* env = std::getenv("TOMODEM_MEMORY_LIMIT_MB"); env && *env) {
        char* end = nullptr;
        const double mb = std::strtod(env, &end);
        if (end == env || *end != '\0' || !(mb >= 0))
            throw InvalidInput(std::string("TOMODEM_MEMORY_LIMIT_MB: '") + env + "' is not a number of megabytes");
        a = std::min<std::uint64_t>(a, static_cast<std::uint64_t>(mb * 1024.0 * 1024.0));
    }
    return a;
}

std::string format_bytes(std::uint64_t bytes) {
    const double b = static_cast<double>(bytes);
    char buf[32];
    if (b >= 1e12) std::snprintf(buf, sizeof buf, "%.1f TB", b / 1e12);
    else if (b >= 1e9) std::snprintf(buf, sizeof buf, "%.1f GB", b / 1e9);
    else if (b >= 1e6) std::snprintf(buf, sizeof buf, "%.0f MB", b / 1e6);
    else if (b >= 1e3) std::snprintf(buf, sizeof buf, "%.0f kB", b / 1e3);
    else std::snprintf(buf, sizeof buf, "%.0f B", b);
    return buf;
}

void check_memory(std::uint64_t bytes, const std::string& what, const std::string& hint) {
    const std::uint64_t avail = available_memory_bytes();
    if (bytes <= avail) return;
    std::string msg = what + " needs " + format_bytes(bytes) + ", " + format_bytes(avail) + " available";
    if (!hint.empty()) msg += "; " + hint;
    throw ResourceLimit(msg);
}

std::uint64_t checked_product(std::initializer_list<std::uint64_t> factors, const std::string& what) {
    std::uint64_t p = 1;
    for (std::uint64_t f : factors) {
        if (f != 0 && p > unlimited / f) throw ResourceLimit(what + ": size overflows 64 bits (absurd dimensions)");
        p *= f;
    }
    return p;
}

}  // namespace tomodem
