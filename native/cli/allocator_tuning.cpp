// Why the CLI re-executes itself once with glibc malloc tunables:
//
// Detection allocates and frees volume-sized buffers stage after stage (the
// smoothed image, masks, distance map, labels, the refinement's slice ring).
// glibc maps every block above its dynamic mmap threshold afresh and unmaps
// it on free, so each new buffer takes one page fault per 4 KiB page, and on
// a virtual machine a fault is dear. Measured on the development VM (AMD
// EPYC, 2 vCPUs, Linux 6.18, transparent huge pages in `madvise` mode),
// `segment`, medians of 5 interleaved runs, the same bead lists:
//   medium at 1/2: 1.29 -> 1.09 s; the paper-size 4_5 at 1/4: 38.7 -> 19.9 s
//   (system time 17.6 -> 4.7 s), peak RSS the same (1.04 GB).
// The settings: blocks up to 32 MiB (glibc's largest fixed mmap threshold)
// come from the heap and freed heap memory is kept (trim threshold 512 MiB)
// for the next stage's buffers; heap and mapped blocks are advised onto
// transparent huge pages (glibc.malloc.hugetlb=1: 512 times fewer faults).
// glibc reads its tunables only at start-up, hence the re-execution; the JNI
// library inside ImageJ runs in the JVM's process and is left alone.
#include "allocator_tuning.hpp"

#include <cstdlib>
#include <cstring>
#include <unistd.h>

namespace tomodem::cli {

namespace {
constexpr const char* kTunables =
    "glibc.malloc.hugetlb=1:glibc.malloc.mmap_threshold=33554432:glibc.malloc.trim_threshold=536870912";
constexpr const char* kMarker = "TOMODEM_MALLOC_TUNED";  // set for the re-executed process only
}  // namespace

void tune_allocator(char** argv) {
#if defined(__GLIBC__)
    if (std::getenv(kMarker)) {
        // The re-executed process: glibc has read the tunables; the
        // environment goes back to the user's for anything started from here.
        unsetenv("GLIBC_TUNABLES");
        unsetenv(kMarker);
        return;
    }
    const char* off = std::getenv("TOMODEM_MALLOC_TUNING");
    if ((off && std::strcmp(off, "0") == 0) || std::getenv("GLIBC_TUNABLES")) return;  // the user's choice
    if (setenv("GLIBC_TUNABLES", kTunables, 1) != 0 || setenv(kMarker, "1", 1) != 0) return;
    execv("/proc/self/exe", argv);
    // No /proc or no exec: run as we are, untuned.
    unsetenv("GLIBC_TUNABLES");
    unsetenv(kMarker);
#else
    (void)argv;
#endif
}

}  // namespace tomodem::cli
