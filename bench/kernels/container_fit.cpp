// Time of the container fit alone (fit_container: cylinder, bottom plane, hole),
// without the process start-up and file I/O that the CLI figure of the
// container section includes. Issue 5's target is under 50 ms for 2000 beads.
// The bead list comes from TOMODEM_BENCH_CONTAINER_BEADS (the container
// section points it at its 1 %-noise + 2 %-false-detection list), so the kernel
// times the same list the accuracy rows score.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <string>

#include "tomodem/container_fit.hpp"
#include "tomodem/io.hpp"

namespace {

void BM_FitContainer(benchmark::State& state) {
    const char* path = std::getenv("TOMODEM_BENCH_CONTAINER_BEADS");
    if (!path || !*path) {
        state.SkipWithError("TOMODEM_BENCH_CONTAINER_BEADS is not set (bench/sections/40_container.sh sets it)");
        return;
    }
    const tomodem::BeadList beads = tomodem::read_beads_csv(path);
    for (auto _ : state) {
        auto fit = tomodem::fit_container(beads);
        benchmark::DoNotOptimize(fit.container.radius_um);
    }
    state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * static_cast<int64_t>(beads.size()));
    state.counters["beads"] = static_cast<double>(beads.size());
}
BENCHMARK(BM_FitContainer)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
