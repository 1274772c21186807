// segment_file: the voxel size comes from the TIFF calibration or --voxel-um,
// never from a guess.
#include <gtest/gtest.h>
#include <tiffio.h>

#include <cstdio>
#include <string>
#include <vector>

#include "tomodem/segment.hpp"

namespace tomodem {
namespace {

// An 8-bit stack written with plain libtiff: no resolution, no ImageJ description.
void write_uncalibrated(const std::string& path, std::size_t n) {
    TIFF* t = TIFFOpen(path.c_str(), "w");
    ASSERT_NE(t, nullptr);
    std::vector<uint8_t> row(n, 145);
    for (std::size_t k = 0; k < n; ++k) {
        TIFFSetField(t, TIFFTAG_IMAGEWIDTH, static_cast<uint32_t>(n));
        TIFFSetField(t, TIFFTAG_IMAGELENGTH, static_cast<uint32_t>(n));
        TIFFSetField(t, TIFFTAG_BITSPERSAMPLE, 8);
        TIFFSetField(t, TIFFTAG_SAMPLESPERPIXEL, 1);
        TIFFSetField(t, TIFFTAG_PHOTOMETRIC, PHOTOMETRIC_MINISBLACK);
        TIFFSetField(t, TIFFTAG_PLANARCONFIG, PLANARCONFIG_CONTIG);
        TIFFSetField(t, TIFFTAG_ROWSPERSTRIP, static_cast<uint32_t>(n));
        for (std::size_t j = 0; j < n; ++j) {
            for (std::size_t i = 0; i < n; ++i) row[i] = static_cast<uint8_t>(140 + (i * 7 + j * 13 + k * 5) % 11);
            TIFFWriteScanline(t, row.data(), static_cast<uint32_t>(j), 0);
        }
        TIFFWriteDirectory(t);
    }
    TIFFClose(t);
}

TEST(SegmentFile, RefusesToGuessTheVoxelSize) {
    const std::string path = std::string(TOMODEM_BINARY_DIR) + "/segment_uncalibrated_test.tif";
    write_uncalibrated(path, 24);
    try {
        segment_file(path, {});
        FAIL() << "expected InvalidInput";
    } catch (const InvalidInput& e) {
        EXPECT_NE(std::string(e.what()).find("--voxel-um"), std::string::npos) << e.what();
    }
    SegmentOptions o;
    o.voxel_um = std::array<double, 3>{4, 4, 4};
    const auto r = segment_file(path, o);  // one phase: no beads, no error
    EXPECT_TRUE(r.beads.empty());
    EXPECT_EQ(r.report.spacing_source, "option");
    EXPECT_DOUBLE_EQ(r.report.spacing.x, 4.0);
    std::remove(path.c_str());
}

}  // namespace
}  // namespace tomodem
