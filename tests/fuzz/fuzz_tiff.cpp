// libFuzzer target: the TIFF stack reader (tomodem::read_tiff_info and
// tomodem::TiffSlabReader) on a file holding the fuzz input. Headers that
// claim absurd sizes must be refused before allocating (the fuzzer runs with
// -rss_limit_mb / -malloc_limit_mb, so an allocation from a header alone is a
// crash). Stacks that open are read slab by slab within a fixed budget.
#include <algorithm>
#include <vector>

#include "fuzz_common.hpp"
#include "tomodem/volume.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    static const std::string path = tomodem::fuzz::scratch_path(".tif");
    tomodem::fuzz::write_scratch(path, data, size);
    tomodem::fuzz::expect_clean([&] {
        const tomodem::TiffStackInfo info = tomodem::read_tiff_info(path);
        tomodem::TiffSlabReader in(path);
        if (!(in.info().dims == info.dims)) std::abort();
        // No compression is accepted, so a stack that opened holds all its
        // voxels in the file: a reader claiming more accepted a truncated file.
        const unsigned __int128 claimed = static_cast<unsigned __int128>(info.dims.nx) * info.dims.ny * info.dims.nz *
                                          tomodem::voxel_bytes(info.type);
        if (claimed > size) std::abort();
        const std::size_t slice_bytes = info.dims.slice() * tomodem::voxel_bytes(info.type);
        if (slice_bytes == 0) return;
        std::vector<unsigned char> buf(slice_bytes);
        const std::size_t nz = std::min<std::size_t>(info.dims.nz, 16);
        for (std::size_t k = 0; k < nz; ++k) in.read_raw(k, 1, buf.data());
        (void)in.read_slab<float>(0, std::min<std::size_t>(nz, 2));
    });
    std::remove(path.c_str());
    return 0;
}
