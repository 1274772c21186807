// Files TomoDEM must refuse, each with one exception naming the file and the
// reason: missing, not a TIFF, truncated, compressed, tiled, RGB, 1-bit,
// signed, 64-bit, pages of different sizes, absurd dimensions, hyperstacks,
// and random corruption (never a crash).
#include <gtest/gtest.h>
#include <tiffio.h>

#include <cstring>
#include <random>

#include "tomodem/volume.hpp"
#include "volume/tiff_format.hpp"
#include "volume/volume_test_support.hpp"

namespace tomodem {
namespace {

using test::LibtiffSpec;
using test::ScratchDir;

// Runs f, expects exception E whose message names `path` and contains `reason`.
template <class E, class F>
void expect_error(F&& f, const std::string& path, const std::string& reason) {
    try {
        f();
        ADD_FAILURE() << "no error for " << path << " (expected: " << reason << ")";
    } catch (const E& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find(path), std::string::npos) << "message does not name the file: " << m;
        EXPECT_NE(m.find(reason), std::string::npos) << "message lacks \"" << reason << "\": " << m;
        EXPECT_EQ(m.find('\n'), std::string::npos) << "message is not one line: " << m;
    } catch (const std::exception& e) {
        ADD_FAILURE() << "wrong exception type for " << path << ": " << e.what();
    }
}

template <class E>
void expect_refused(const std::string& path, const std::string& reason) {
    expect_error<E>([&] { TiffSlabReader in(path); }, path, reason);
    expect_error<E>([&] { (void)read_tiff_info(path); }, path, reason);
    expect_error<E>([&] { (void)read_tiff(path); }, path, reason);
}

std::string libtiff_file(const ScratchDir& dir, const std::string& name, const LibtiffSpec& spec) {
    const std::string path = dir.file(name);
    test::write_libtiff(path, spec);
    return path;
}

TEST(TiffErrors, MissingFileIsAnIoError) {
    ScratchDir dir("missing");
    expect_refused<IoError>(dir.file("nope.tif"), "No such file");
}

TEST(TiffErrors, NotATiffIsInvalidInput) {
    ScratchDir dir("notiff");
    test::write_bytes(dir.file("text.tif"), std::vector<char>(100, 'a'));
    expect_refused<InvalidInput>(dir.file("text.tif"), "not a TIFF");
    test::write_bytes(dir.file("empty.tif"), {});
    expect_refused<InvalidInput>(dir.file("empty.tif"), "not a TIFF");
}

TEST(TiffErrors, CompressedFilesAreRefused) {
    ScratchDir dir("compressed");
    for (auto [c, name] : {std::pair{COMPRESSION_LZW, "LZW"}, std::pair{COMPRESSION_ADOBE_DEFLATE, "Deflate"},
                           std::pair{COMPRESSION_PACKBITS, "PackBits"}}) {
        LibtiffSpec spec;
        spec.compression = static_cast<std::uint16_t>(c);
        expect_refused<InvalidInput>(libtiff_file(dir, std::string(name) + ".tif", spec),
                                     std::string("compressed (") + name);
    }
}

TEST(TiffErrors, TiledFilesAreRefused) {
    ScratchDir dir("tiled");
    LibtiffSpec spec;
    spec.tiled = true;
    spec.width = 32;
    spec.height = 32;
    expect_refused<InvalidInput>(libtiff_file(dir, "tiled.tif", spec), "tiled");
}

TEST(TiffErrors, RgbAndMultiSampleFilesAreRefused) {
    ScratchDir dir("rgb");
    LibtiffSpec rgb;
    rgb.samples = 3;
    rgb.photometric = PHOTOMETRIC_RGB;
    expect_refused<InvalidInput>(libtiff_file(dir, "rgb.tif", rgb), "3 samples per pixel");
    LibtiffSpec two;
    two.samples = 2;  // gray + alpha
    expect_refused<InvalidInput>(libtiff_file(dir, "ga.tif", two), "2 samples per pixel");
}

TEST(TiffErrors, OneBitFilesAreRefused) {
    ScratchDir dir("bilevel");
    LibtiffSpec spec;
    spec.bits = 1;
    expect_refused<InvalidInput>(libtiff_file(dir, "bits.tif", spec), "1-bit");
}

TEST(TiffErrors, SignedAnd64BitAnd32BitIntegerFilesAreRefused) {
    ScratchDir dir("types");
    LibtiffSpec s16;
    s16.bits = 16;
    s16.sample_format = SAMPLEFORMAT_INT;
    expect_refused<InvalidInput>(libtiff_file(dir, "s16.tif", s16), "signed 16-bit integer");
    LibtiffSpec f64;
    f64.bits = 64;
    f64.sample_format = SAMPLEFORMAT_IEEEFP;
    expect_refused<InvalidInput>(libtiff_file(dir, "f64.tif", f64), "64-bit float");
    LibtiffSpec u32;
    u32.bits = 32;
    expect_refused<InvalidInput>(libtiff_file(dir, "u32.tif", u32), "32-bit unsigned integer");
    LibtiffSpec s8;
    s8.sample_format = SAMPLEFORMAT_INT;
    expect_refused<InvalidInput>(libtiff_file(dir, "s8.tif", s8), "signed 8-bit integer");
}

TEST(TiffErrors, PagesOfDifferentSizesAreRefused) {
    ScratchDir dir("sizes");
    LibtiffSpec spec;
    spec.pages = 3;
    spec.odd_page = 1;
    spec.odd_width = 20;
    expect_refused<InvalidInput>(libtiff_file(dir, "sizes.tif", spec), "page 2 is 20x12, page 1 is 16x12");
}

TEST(TiffErrors, TruncatedSingleSliceIsAnIoError) {
    ScratchDir dir("trunc1");
    const std::string path = dir.file("one.tif");
    write_tiff(path, test::formula_volume<std::uint16_t>({64, 64, 1}, {1, 1, 1}));
    auto bytes = test::read_bytes(path);
    bytes.resize(bytes.size() - 1000);  // cut into the pixel data
    test::write_bytes(path, bytes);
    expect_refused<IoError>(path, "truncated");
}

TEST(TiffErrors, TruncatedImageJStackIsAnIoError) {
    ScratchDir dir("truncij");
    const std::string path = dir.file("stack.tif");
    write_tiff(path, test::formula_volume<std::uint8_t>({32, 32, 5}, {1, 1, 1}));
    auto bytes = test::read_bytes(path);
    bytes.resize(bytes.size() / 2);  // the trailing page headers and half the slices are gone
    test::write_bytes(path, bytes);
    expect_refused<IoError>(path, "truncated");
}

TEST(TiffErrors, TruncatedLargeLayoutStackIsAnIoError) {
    ScratchDir dir("trunclarge");
    const std::string path = dir.file("stack.tif");
    {
        detail::ScopedMultiIfdLimit limit(64);
        write_tiff(path, test::formula_volume<std::uint8_t>({32, 32, 5}, {1, 1, 1}));
    }
    auto bytes = test::read_bytes(path);
    bytes.resize(bytes.size() - 10);
    test::write_bytes(path, bytes);
    expect_refused<IoError>(path, "truncated: ImageJ stack of 5 slices");
}

TEST(TiffErrors, TruncatedLibtiffStackIsAnIoError) {
    ScratchDir dir("trunclib");
    LibtiffSpec spec;
    spec.pages = 4;
    spec.width = 64;
    spec.height = 64;
    spec.rows_per_strip = 64;
    const std::string path = libtiff_file(dir, "lib.tif", spec);
    auto bytes = test::read_bytes(path);
    bytes.resize(bytes.size() - 2000);  // into the last page's pixels: its header is gone
    test::write_bytes(path, bytes);
    expect_refused<IoError>(path, "truncated");
}

TEST(TiffErrors, AbsurdDimensionsAreRefusedBeforeAllocating) {
    ScratchDir dir("absurd");
    const std::string path = dir.file("absurd.tif");
    write_tiff(path, test::formula_volume<std::uint8_t>({8, 8, 1}, {1, 1, 1}));
    const auto original = test::read_bytes(path);
    // TomoDEM's writer: IFD at 8, entry 1 = ImageWidth (value at byte 30),
    // entry 2 = ImageLength (42), entry 9 = RowsPerStrip (126), 10 = StripByteCounts (138).
    auto patched = [&](std::uint32_t side, std::uint32_t strip_bytes) {
        auto bytes = original;
        for (std::size_t at : {30, 42, 126}) std::memcpy(bytes.data() + at, &side, 4);
        std::memcpy(bytes.data() + 138, &strip_bytes, 4);
        test::write_bytes(path, bytes);
    };
    // 100000 x 100000 voxels = 10 GB claimed by a 400-byte file.
    patched(100000, 4000000000u);
    expect_refused<IoError>(path, "claims 100000x100000 8-bit voxels (9.3 GiB) but the file has");
    // Past what libtiff itself accepts: refused as corrupt, never allocated.
    patched(3000000000u, 4000000000u);
    expect_refused<InvalidInput>(path, "corrupt");
}

TEST(TiffErrors, ImageJHyperstacksAreRefused) {
    ScratchDir dir("hyper");
    LibtiffSpec spec;
    spec.pages = 4;
    spec.description = "ImageJ=1.53t\nimages=4\nchannels=2\nslices=2\nhyperstack=true\n";
    expect_refused<InvalidInput>(libtiff_file(dir, "c2.tif", spec), "2 channels");
    spec.description = "ImageJ=1.53t\nimages=4\nslices=2\nframes=2\nhyperstack=true\n";
    expect_refused<InvalidInput>(libtiff_file(dir, "t2.tif", spec), "2 slices and 2 frames");
}

TEST(TiffErrors, CorruptFilesNeverCrashAndNameTheFile) {
    // Deterministic random damage to a small ImageJ-layout stack: every outcome
    // is either a clean read or a tomodem::Error naming the file.
    ScratchDir dir("fuzz");
    const std::string good = dir.file("good.tif");
    write_tiff(good, test::formula_volume<std::uint16_t>({9, 7, 4}, {0.5, 0.5, 1}));
    const auto original = test::read_bytes(good);
    std::mt19937 rng(12345);
    int refused = 0;
    for (int trial = 0; trial < 300; ++trial) {
        auto bytes = original;
        const int flips = 1 + trial % 4;
        for (int f = 0; f < flips; ++f) {
            // Mostly the header region, where the structure lives.
            const std::size_t at = (trial % 3 == 0) ? rng() % bytes.size() : rng() % std::min<std::size_t>(400, bytes.size());
            bytes[at] = static_cast<char>(rng() & 0xFF);
        }
        const std::string path = dir.file("bad" + std::to_string(trial) + ".tif");
        test::write_bytes(path, bytes);
        try {
            TiffSlabReader in(path);
            const auto& d = in.info().dims;
            std::vector<char> buf(d.slice() * voxel_bytes(in.info().type));
            for (std::size_t k = 0; k < d.nz; ++k) in.read_raw(k, 1, buf.data());
        } catch (const Error& e) {
            ++refused;
            EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
        }
        std::remove(path.c_str());
    }
    EXPECT_GT(refused, 0);
}

}  // namespace
}  // namespace tomodem
