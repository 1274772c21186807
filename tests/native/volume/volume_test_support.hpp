// Helpers of the volume tests: a scratch folder per test, the voxel formulas
// shared with ImageJFixtures.java, and a libtiff writer for files TomoDEM must
// refuse (compressed, tiled, RGB, 1-bit, signed, 64-bit, mixed sizes, ...).
#pragma once

#include <gtest/gtest.h>
#include <tiffio.h>
#include <unistd.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "tomodem/volume.hpp"

namespace tomodem::test {

namespace fs = std::filesystem;

// A fresh folder under the system temp dir, removed with its contents.
class ScratchDir {
public:
    explicit ScratchDir(const std::string& tag) {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        std::string name = "tomodem_volume_" + std::to_string(::getpid()) + "_" + tag;
        if (info) name += std::string("_") + info->test_suite_name() + "_" + info->name();
        for (char& c : name)
            if (c == '/') c = '_';  // typed tests are named "Suite/0"
        path_ = fs::temp_directory_path() / name;
        fs::remove_all(path_);
        fs::create_directories(path_);
    }
    ~ScratchDir() {
        std::error_code ec;
        fs::remove_all(path_, ec);
    }
    std::string file(const std::string& name) const { return (path_ / name).string(); }
    const fs::path& path() const { return path_; }

private:
    fs::path path_;
};

// The formulas of ImageJFixtures.java (integers exact; floats are multiples of
// 1/8 well inside float's 24-bit mantissa, so both languages agree bit for bit).
inline std::uint8_t value_u8(std::size_t i, std::size_t j, std::size_t k) {
    return static_cast<std::uint8_t>((i * 7 + j * 13 + k * 29) % 256);
}
inline std::uint16_t value_u16(std::size_t i, std::size_t j, std::size_t k) {
    return static_cast<std::uint16_t>((i * 131 + j * 257 + k * 1031 + 40000) % 65536);
}
inline float value_f32(std::size_t i, std::size_t j, std::size_t k) {
    return float(i) * 0.5f - float(j) * 0.25f + float(k) * 1.5f + 0.125f;
}

template <class T>
T formula(std::size_t i, std::size_t j, std::size_t k) {
    if constexpr (std::is_same_v<T, std::uint8_t>) return value_u8(i, j, k);
    if constexpr (std::is_same_v<T, std::uint16_t>) return value_u16(i, j, k);
    if constexpr (std::is_same_v<T, float>) return value_f32(i, j, k);
}

template <class T>
Volume<T> formula_volume(Dims d, Spacing s, std::size_t k0 = 0) {
    Volume<T> v(d, s);
    for (std::size_t k = 0; k < d.nz; ++k)
        for (std::size_t j = 0; j < d.ny; ++j)
            for (std::size_t i = 0; i < d.nx; ++i) v(i, j, k) = formula<T>(i, j, k + k0);
    return v;
}

// Index of the first voxel where a and b differ (bitwise for floats), or -1.
template <class T>
long long first_difference(const Volume<T>& a, const Volume<T>& b) {
    if (a.dims() != b.dims()) return 0;
    for (std::size_t n = 0; n < a.size(); ++n)
        if (std::memcmp(&a.data()[n], &b.data()[n], sizeof(T)) != 0) return static_cast<long long>(n);
    return -1;
}

// What a libtiff-written test file looks like.
struct LibtiffSpec {
    std::uint32_t width = 16, height = 12;
    std::uint32_t pages = 3;
    std::uint16_t bits = 8, samples = 1, sample_format = SAMPLEFORMAT_UINT;
    std::uint16_t photometric = PHOTOMETRIC_MINISBLACK;
    std::uint16_t compression = COMPRESSION_NONE;
    bool tiled = false;
    std::uint32_t rows_per_strip = 4;
    std::string description;  // empty: none
    std::uint32_t odd_page = UINT32_MAX, odd_width = 0;  // page with another width
    bool big_endian = false;
    bool bigtiff = false;
    float xres = 0.0f;  // pixels per unit, with ResolutionUnit cm when set
};

// Writes the file with libtiff; each page's bytes are a simple pattern.
inline void write_libtiff(const std::string& path, const LibtiffSpec& s) {
    TIFFSetWarningHandler(nullptr);
    const std::string mode = std::string("w") + (s.big_endian ? "b" : "l") + (s.bigtiff ? "8" : "");
    TIFF* t = TIFFOpen(path.c_str(), mode.c_str());
    ASSERT_NE(t, nullptr) << path;
    for (std::uint32_t p = 0; p < s.pages; ++p) {
        const std::uint32_t w = p == s.odd_page ? s.odd_width : s.width;
        TIFFSetField(t, TIFFTAG_IMAGEWIDTH, w);
        TIFFSetField(t, TIFFTAG_IMAGELENGTH, s.height);
        TIFFSetField(t, TIFFTAG_BITSPERSAMPLE, s.bits);
        TIFFSetField(t, TIFFTAG_SAMPLESPERPIXEL, s.samples);
        TIFFSetField(t, TIFFTAG_SAMPLEFORMAT, s.sample_format);
        TIFFSetField(t, TIFFTAG_PHOTOMETRIC, s.photometric);
        TIFFSetField(t, TIFFTAG_PLANARCONFIG, PLANARCONFIG_CONTIG);
        TIFFSetField(t, TIFFTAG_COMPRESSION, s.compression);
        if (!s.description.empty()) TIFFSetField(t, TIFFTAG_IMAGEDESCRIPTION, s.description.c_str());
        if (s.xres > 0.0f) {
            TIFFSetField(t, TIFFTAG_XRESOLUTION, s.xres);
            TIFFSetField(t, TIFFTAG_YRESOLUTION, s.xres);
            TIFFSetField(t, TIFFTAG_RESOLUTIONUNIT, RESUNIT_CENTIMETER);
        }
        if (s.pages > 1) {
            TIFFSetField(t, TIFFTAG_SUBFILETYPE, FILETYPE_PAGE);
            TIFFSetField(t, TIFFTAG_PAGENUMBER, p, s.pages);
        }
        const std::size_t row_bytes = (std::size_t(w) * s.bits * s.samples + 7) / 8;
        if (s.tiled) {
            TIFFSetField(t, TIFFTAG_TILEWIDTH, 16u);
            TIFFSetField(t, TIFFTAG_TILELENGTH, 16u);
            const std::size_t tile = TIFFTileSize(t);
            std::vector<unsigned char> buf(tile, static_cast<unsigned char>(p + 1));
            for (std::uint32_t n = 0; n < TIFFNumberOfTiles(t); ++n) TIFFWriteEncodedTile(t, n, buf.data(), tile);
        } else {
            TIFFSetField(t, TIFFTAG_ROWSPERSTRIP, s.rows_per_strip);
            std::vector<unsigned char> row(row_bytes);
            for (std::uint32_t j = 0; j < s.height; ++j) {
                for (std::size_t b = 0; b < row_bytes; ++b) row[b] = static_cast<unsigned char>((b + 3 * j + 7 * p) & 0xFF);
                ASSERT_GE(TIFFWriteScanline(t, row.data(), j, 0), 0);
            }
        }
        ASSERT_TRUE(TIFFWriteDirectory(t));
    }
    TIFFClose(t);
}

inline std::vector<char> read_bytes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::vector<char>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

inline void write_bytes(const std::string& path, const std::vector<char>& bytes) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

}  // namespace tomodem::test
