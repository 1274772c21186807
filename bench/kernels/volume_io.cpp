// Slab throughput of the TIFF stack I/O (volume.hpp): TiffStackWriter writing
// and TiffSlabReader streaming a generated 8-bit stack, for several slab
// heights. Bytes per second are the figure of merit: segment and phantom
// stream every tomograph through these two classes, so their throughput bounds
// the end-to-end time of every large step (ARCHITECTURE.md, "Memory").
#include <benchmark/benchmark.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "tomodem/volume.hpp"

namespace {

constexpr std::size_t kSide = 512;   // 512 x 512 x 128 = 32 MiB of 8-bit voxels
constexpr std::size_t kSlices = 128;

std::string stack_path(const char* name) {
    return (std::filesystem::temp_directory_path() / name).string();
}

// A deterministic, not constant, gray pattern: a constant image would let the
// page cache and the disk see trivially compressible data.
std::vector<uint8_t> make_slices(std::size_t count) {
    std::vector<uint8_t> v(kSide * kSide * count);
    uint32_t s = 12345u;
    for (auto& x : v) {
        s = s * 1664525u + 1013904223u;
        x = static_cast<uint8_t>(s >> 24);
    }
    return v;
}

void BM_TiffStackWriter(benchmark::State& state) {
    const std::size_t slab = static_cast<std::size_t>(state.range(0));
    const auto data = make_slices(slab);
    const std::string path = stack_path("tomodem_bench_write.tif");
    for (auto _ : state) {
        tomodem::TiffStackWriter w(path, {kSide, kSide, kSlices}, tomodem::VoxelType::U8, {4.0, 4.0, 4.0});
        for (std::size_t k = 0; k < kSlices; k += slab) w.write_slices(data.data(), slab);
        w.finish();
    }
    state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * kSide * kSide * kSlices));
    state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * kSlices));  // slices
    std::filesystem::remove(path);
}
BENCHMARK(BM_TiffStackWriter)->Arg(1)->Arg(16)->Arg(64)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_TiffSlabReader(benchmark::State& state) {
    const std::size_t slab = static_cast<std::size_t>(state.range(0));
    const std::string path = stack_path("tomodem_bench_read.tif");
    {
        const auto data = make_slices(kSlices);
        tomodem::TiffStackWriter w(path, {kSide, kSide, kSlices}, tomodem::VoxelType::U8, {4.0, 4.0, 4.0});
        w.write_slices(data.data(), kSlices);
        w.finish();
    }
    tomodem::TiffSlabReader in(path);
    tomodem::Volume<uint8_t> buf;
    uint64_t checksum = 0;
    for (auto _ : state) {
        for (std::size_t k = 0; k < kSlices; k += slab) {
            in.read_slab<uint8_t>(k, slab, buf);
            checksum += buf.data()[buf.size() / 2];
        }
    }
    benchmark::DoNotOptimize(checksum);
    state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * kSide * kSide * kSlices));
    state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * kSlices));
    std::filesystem::remove(path);
}
BENCHMARK(BM_TiffSlabReader)->Arg(1)->Arg(16)->Arg(64)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
