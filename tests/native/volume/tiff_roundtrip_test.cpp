#include <unistd.h>
// Round trips through TomoDEM's own TIFF writer and reader, the file layout the
// writer produces (ImageJ's), slab streaming, folders of slices and raw files.
#include <gtest/gtest.h>
#include <tiffio.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "tomodem/volume.hpp"
#include "volume/tiff_format.hpp"
#include "volume/volume_test_support.hpp"

namespace {
// TiffStackWriter's temporary name: "<path>.partial.<pid>", so two writers never share it.
std::string partial_of(const std::string& path) { return path + ".partial." + std::to_string(::getpid()); }
}  // namespace


namespace tomodem {
namespace {

using test::formula_volume;
using test::ScratchDir;

template <class T>
class TiffRoundTrip : public ::testing::Test {};
using VoxelTypes = ::testing::Types<std::uint8_t, std::uint16_t, float>;
TYPED_TEST_SUITE(TiffRoundTrip, VoxelTypes);

TYPED_TEST(TiffRoundTrip, WritesAndReadsBackVoxelsAndCalibrationExactly) {
    ScratchDir dir("rt");
    const Spacing spacing{0.7, 0.35, 2.5};
    const auto v = formula_volume<TypeParam>({17, 9, 6}, spacing);
    const std::string path = dir.file("stack.tif");
    write_tiff(path, v);

    const TiffStackInfo info = read_tiff_info(path);
    EXPECT_EQ(info.dims, (Dims{17, 9, 6}));
    EXPECT_EQ(info.type, voxel_type_of<TypeParam>());
    EXPECT_TRUE(info.has_calibration);
    EXPECT_TRUE(info.has_z_spacing);
    EXPECT_EQ(info.unit, "micron");
    EXPECT_TRUE(info.imagej_contiguous);
    // Exact: the writer stores 1/spacing as an exact rational (10/7 for 0.7 um).
    EXPECT_EQ(info.spacing, spacing);

    const AnyVolume any = read_tiff(path);
    ASSERT_TRUE(std::holds_alternative<Volume<TypeParam>>(any));
    const auto& back = std::get<Volume<TypeParam>>(any);
    EXPECT_EQ(back.spacing(), spacing);
    EXPECT_EQ(test::first_difference(back, v), -1);
    EXPECT_FALSE(test::fs::exists(partial_of(path)));
}

TYPED_TEST(TiffRoundTrip, SingleSliceKeepsItsZSpacing) {
    ScratchDir dir("one");
    const Spacing spacing{4.0, 4.0, 6.0};
    const auto v = formula_volume<TypeParam>({5, 3, 1}, spacing);
    write_tiff(dir.file("one.tif"), v);
    const auto back = read_tiff_as<TypeParam>(dir.file("one.tif"));
    EXPECT_EQ(back.spacing(), spacing);
    EXPECT_EQ(test::first_difference(back, v), -1);
}

TEST(TiffWriter, WritesImageJLayoutOneStripPerSliceBackToBack) {
    ScratchDir dir("layout");
    const auto v = formula_volume<std::uint16_t>({13, 7, 5}, {0.5, 0.5, 1.25});
    const std::string path = dir.file("layout.tif");
    write_tiff(path, v);

    TIFFSetWarningHandler(nullptr);
    TIFF* t = TIFFOpen(path.c_str(), "rm");
    ASSERT_NE(t, nullptr);
    EXPECT_EQ(TIFFNumberOfDirectories(t), 5);
    char* desc = nullptr;
    ASSERT_TRUE(TIFFGetField(t, TIFFTAG_IMAGEDESCRIPTION, &desc));
    EXPECT_STREQ(desc, "ImageJ=1.53t\nimages=5\nslices=5\nunit=micron\nspacing=1.25\nloop=false\n");
    std::uint16_t unit = 0;
    TIFFGetField(t, TIFFTAG_RESOLUTIONUNIT, &unit);
    EXPECT_EQ(unit, RESUNIT_NONE);
    float xres = 0.f;
    TIFFGetField(t, TIFFTAG_XRESOLUTION, &xres);
    EXPECT_FLOAT_EQ(xres, 2.0f);  // pixels per micron = 1 / 0.5
    std::uint64_t first = 0;
    const std::uint64_t slice = 13 * 7 * 2;
    for (int k = 0; k < 5; ++k) {
        ASSERT_TRUE(TIFFSetDirectory(t, static_cast<tdir_t>(k)));
        std::uint16_t compression = 0;
        TIFFGetFieldDefaulted(t, TIFFTAG_COMPRESSION, &compression);
        EXPECT_EQ(compression, COMPRESSION_NONE);
        EXPECT_EQ(TIFFNumberOfStrips(t), 1u);
        std::uint64_t* offsets = nullptr;
        std::uint64_t* counts = nullptr;
        ASSERT_TRUE(TIFFGetField(t, TIFFTAG_STRIPOFFSETS, &offsets));
        ASSERT_TRUE(TIFFGetField(t, TIFFTAG_STRIPBYTECOUNTS, &counts));
        if (k == 0) first = offsets[0];
        EXPECT_EQ(offsets[0], first + k * slice) << "slice " << k;  // what ImageJ assumes from images=5
        EXPECT_EQ(counts[0], slice);
    }
    TIFFClose(t);
    const auto bytes = test::read_bytes(path);
    EXPECT_EQ(bytes[0], 'I');
    EXPECT_EQ(bytes[1], 'I');
}

TEST(TiffWriter, LargeStackLayoutIsOneHeaderAndContiguousSlices) {
    ScratchDir dir("large");
    const auto v = formula_volume<std::uint8_t>({31, 9, 7}, {2.0, 2.0, 3.0});
    const std::string path = dir.file("large.tif");
    {
        // The writer switches at 4 GiB; lowered, a 2 KB stack takes the same path.
        detail::ScopedMultiIfdLimit limit(1024);
        write_tiff(path, v);
    }
    TIFFSetWarningHandler(nullptr);
    TIFF* t = TIFFOpen(path.c_str(), "rm");
    ASSERT_NE(t, nullptr);
    EXPECT_EQ(TIFFNumberOfDirectories(t), 1);
    std::uint64_t* offsets = nullptr;
    ASSERT_TRUE(TIFFGetField(t, TIFFTAG_STRIPOFFSETS, &offsets));
    const std::uint64_t data_start = offsets[0];
    TIFFClose(t);
    // Nothing after the slices: data_start + nz * slice, padded to even.
    const std::uint64_t end = data_start + 31 * 9 * 7;
    EXPECT_EQ(test::fs::file_size(path), end + (end & 1));

    const TiffStackInfo info = read_tiff_info(path);
    EXPECT_EQ(info.dims, (Dims{31, 9, 7}));
    EXPECT_TRUE(info.imagej_contiguous);
    EXPECT_EQ(info.spacing, (Spacing{2.0, 2.0, 3.0}));
    EXPECT_EQ(test::first_difference(read_tiff_as<std::uint8_t>(path), v), -1);
}

TEST(TiffWriter, DestroyedBeforeFinishLeavesNoFile) {
    ScratchDir dir("partial");
    const std::string path = dir.file("out.tif");
    const auto v = formula_volume<std::uint8_t>({8, 8, 4}, {1, 1, 1});
    {
        TiffStackWriter w(path, v.dims(), VoxelType::U8, v.spacing());
        w.write_slices(v.data(), 2);
        EXPECT_EQ(w.slices_written(), 2u);
        EXPECT_TRUE(test::fs::exists(partial_of(path)));
        EXPECT_FALSE(test::fs::exists(path));
    }
    EXPECT_FALSE(test::fs::exists(partial_of(path)));
    EXPECT_FALSE(test::fs::exists(path));
}

TEST(TiffWriter, FinishWithMissingSlicesThrowsAndLeavesNoFile) {
    ScratchDir dir("short");
    const std::string path = dir.file("out.tif");
    const auto v = formula_volume<std::uint8_t>({8, 8, 4}, {1, 1, 1});
    {
        TiffStackWriter w(path, v.dims(), VoxelType::U8, v.spacing());
        w.write_slices(v.data(), 3);
        EXPECT_THROW(w.finish(), InvalidInput);
    }
    EXPECT_FALSE(test::fs::exists(path));
    EXPECT_FALSE(test::fs::exists(partial_of(path)));
}

TEST(TiffWriter, ReplacesAnExistingFileOnlyOnFinish) {
    ScratchDir dir("replace");
    const std::string path = dir.file("out.tif");
    const auto old_v = formula_volume<std::uint8_t>({4, 4, 2}, {1, 1, 1});
    write_tiff(path, old_v);
    const auto v = formula_volume<std::uint8_t>({8, 8, 4}, {1, 1, 1}, 3);
    {
        TiffStackWriter w(path, v.dims(), VoxelType::U8, v.spacing());
        w.write_slices(v.data(), 4);
        EXPECT_EQ(read_tiff_info(path).dims, old_v.dims());  // still the old file
        w.finish();
    }
    EXPECT_EQ(test::first_difference(read_tiff_as<std::uint8_t>(path), v), -1);
}

TEST(TiffWriter, RefusesWrongTypeTooManySlicesAndBadArguments) {
    ScratchDir dir("refuse");
    const std::string path = dir.file("out.tif");
    std::vector<std::uint16_t> u16(64);
    std::vector<std::uint8_t> u8(64 * 3);
    {
        TiffStackWriter w(path, {8, 8, 2}, VoxelType::U8, {1, 1, 1});
        EXPECT_THROW(w.write_slices(u16.data(), 1), InvalidInput);
        EXPECT_THROW(w.write_slices(u8.data(), 3), InvalidInput);
        w.write_slices(u8.data(), 2);
        w.finish();
        EXPECT_THROW(w.write_slices(u8.data(), 1), InvalidInput);
    }
    EXPECT_THROW(TiffStackWriter(path, {0, 8, 2}, VoxelType::U8, {1, 1, 1}), InvalidInput);
    EXPECT_THROW(TiffStackWriter(path, {8, 8, 2}, VoxelType::U8, {0.0, 1, 1}), InvalidInput);
    EXPECT_THROW(TiffStackWriter(path, {8, 8, 2}, VoxelType::U8, {1, std::nan(""), 1}), InvalidInput);
    EXPECT_THROW(TiffStackWriter(path, {70000, 70000, 1}, VoxelType::U8, {1, 1, 1}), InvalidInput);
    EXPECT_THROW(TiffStackWriter(dir.file("no/such/dir/out.tif"), {8, 8, 2}, VoxelType::U8, {1, 1, 1}), IoError);
}

TEST(TiffSlabReader, SlabsEqualTheWholeRead) {
    ScratchDir dir("slabs");
    const auto v = formula_volume<std::uint16_t>({20, 10, 37}, {1.5, 1.5, 1.5});
    const std::string path = dir.file("slabs.tif");
    write_tiff(path, v);
    TiffSlabReader in(path);
    const auto whole = in.read_slab<std::uint16_t>(0, 37);
    EXPECT_EQ(test::first_difference(whole, v), -1);
    for (std::size_t k0 = 0; k0 < 37; k0 += 5) {
        const std::size_t n = std::min<std::size_t>(5, 37 - k0);
        const auto slab = in.read_slab<std::uint16_t>(k0, n);
        ASSERT_EQ(slab.dims(), (Dims{20, 10, n}));
        EXPECT_EQ(std::memcmp(slab.data(), whole.slice(k0), n * 200 * sizeof(std::uint16_t)), 0) << "slab at " << k0;
        std::vector<std::uint16_t> raw(n * 200);
        in.read_raw(k0, n, raw.data());
        EXPECT_EQ(std::memcmp(raw.data(), whole.slice(k0), raw.size() * sizeof(std::uint16_t)), 0);
    }
    // Into a reused volume: the storage stays where it is while the dims match.
    Volume<std::uint16_t> reused;
    in.read_slab(0, 5, reused);
    const std::uint16_t* storage = reused.data();
    for (std::size_t k0 = 5; k0 + 5 <= 37; k0 += 5) {
        in.read_slab(k0, 5, reused);
        EXPECT_EQ(reused.data(), storage);
        EXPECT_EQ(std::memcmp(reused.data(), whole.slice(k0), 5 * 200 * sizeof(std::uint16_t)), 0) << k0;
    }
    Volume<float> as_float;
    in.read_slab(35, 2, as_float);
    EXPECT_EQ(as_float.dims(), (Dims{20, 10, 2}));
    EXPECT_EQ(as_float(3, 4, 1), float(whole(3, 4, 36)));
    EXPECT_EQ(as_float.spacing(), (Spacing{1.5, 1.5, 1.5}));
    EXPECT_THROW(in.read_slab<std::uint16_t>(35, 3), InvalidInput);
    EXPECT_THROW(in.read_slab<std::uint16_t>(38, 0), InvalidInput);
    EXPECT_EQ(in.read_slab<std::uint16_t>(37, 0).size(), 0u);
}

TEST(TiffSlabReader, ReadsLibtiffStacksWithManyStripsInEitherByteOrder) {
    ScratchDir dir("libtiff");
    for (bool big_endian : {false, true}) {
        test::LibtiffSpec spec;
        spec.bits = 16;
        spec.width = 21;
        spec.height = 11;
        spec.pages = 4;
        spec.rows_per_strip = 3;  // 4 strips per page, the last one short
        spec.big_endian = big_endian;
        const std::string path = dir.file(big_endian ? "mm.tif" : "ii.tif");
        test::write_libtiff(path, spec);
        const auto info = read_tiff_info(path);
        EXPECT_EQ(info.dims, (Dims{21, 11, 4}));
        EXPECT_EQ(info.type, VoxelType::U16);
        EXPECT_FALSE(info.has_calibration);
        EXPECT_FALSE(info.imagej_contiguous);
        const auto bytes = test::read_bytes(path);
        EXPECT_EQ(bytes[0], big_endian ? 'M' : 'I');
        const auto v = read_tiff_as<std::uint16_t>(path);
        // write_libtiff hands libtiff row bytes (b + 3j + 7p) & 0xFF in host
        // order, which libtiff stores swapped in a big-endian file; read back,
        // voxel i must again be bytes 2i (low) and 2i+1 (high) on either order.
        for (std::size_t k = 0; k < 4; ++k)
            for (std::size_t j = 0; j < 11; ++j)
                for (std::size_t i = 0; i < 21; ++i) {
                    const unsigned b0 = (2 * i + 3 * j + 7 * k) & 0xFF, b1 = (2 * i + 1 + 3 * j + 7 * k) & 0xFF;
                    const std::uint16_t want = std::uint16_t(b0 | (b1 << 8));
                    ASSERT_EQ(v(i, j, k), want) << path << " at " << i << "," << j << "," << k;
                }
    }
}

TEST(TiffSlabReader, ReadsBigTiffWithItsCalibration) {
    ScratchDir dir("bigtiff");
    test::LibtiffSpec spec;
    spec.bigtiff = true;
    spec.bits = 16;
    spec.big_endian = true;
    spec.pages = 3;
    spec.xres = 2000.0f;  // pixels per cm: 5 um
    const std::string path = dir.file("big.tif");
    test::write_libtiff(path, spec);
    EXPECT_EQ(test::read_bytes(path)[2], 0);  // "MM", 43: BigTIFF
    EXPECT_EQ(test::read_bytes(path)[3], 43);
    const TiffStackInfo info = read_tiff_info(path);
    EXPECT_EQ(info.dims, (Dims{16, 12, 3}));
    EXPECT_TRUE(info.has_calibration);
    EXPECT_EQ(info.unit, "cm");
    EXPECT_EQ(info.spacing.x, 5.0);  // the exact rational, not libtiff's float
    EXPECT_EQ(info.spacing.z, 5.0);
    EXPECT_FALSE(info.has_z_spacing);
    const auto v = read_tiff_as<std::uint16_t>(path);
    const unsigned b0 = (2 * 3 + 3 * 2 + 7 * 1) & 0xFF, b1 = (2 * 3 + 1 + 3 * 2 + 7 * 1) & 0xFF;
    EXPECT_EQ(v(3, 2, 1), std::uint16_t(b0 | (b1 << 8)));
}

TEST(TiffSlabReader, LibtiffStackClaimingImagesNIsReadByItsPageHeaders) {
    // TOOLCHAIN.md's trap: libtiff puts each page's IFD after its data, so the
    // slices are not contiguous and ImageJ, believing "images=3", would read
    // garbage. TomoDEM follows the page headers and says the layout is not
    // ImageJ's.
    ScratchDir dir("trap");
    test::LibtiffSpec spec;
    spec.pages = 3;
    spec.description = "ImageJ=1.53t\nimages=3\nslices=3\n";
    const std::string path = dir.file("trap.tif");
    test::write_libtiff(path, spec);
    TiffSlabReader in(path);
    EXPECT_EQ(in.info().dims.nz, 3u);
    EXPECT_FALSE(in.info().imagej_contiguous);
    const auto v = in.read_slab<std::uint8_t>(0, 3);
    for (std::size_t k = 0; k < 3; ++k)
        for (std::size_t j = 0; j < spec.height; ++j)
            for (std::size_t i = 0; i < spec.width; ++i) ASSERT_EQ(v(i, j, k), (i + 3 * j + 7 * k) & 0xFF);
}

TEST(TiffSlabReader, ConvertsKeepingValuesAndClamping) {
    ScratchDir dir("convert");
    Volume<float> f({4, 1, 1}, {1, 1, 1});
    f(0, 0, 0) = -3.0f;
    f(1, 0, 0) = 2.5f;  // nearest, ties to even
    f(2, 0, 0) = 300.7f;
    f(3, 0, 0) = 70000.0f;
    write_tiff(dir.file("f.tif"), f);
    const auto u8 = read_tiff_as<std::uint8_t>(dir.file("f.tif"));
    EXPECT_EQ(u8.values(), (std::vector<std::uint8_t>{0, 2, 255, 255}));
    const auto u16 = read_tiff_as<std::uint16_t>(dir.file("f.tif"));
    EXPECT_EQ(u16.values(), (std::vector<std::uint16_t>{0, 2, 301, 65535}));

    Volume<std::uint16_t> w({3, 1, 1}, {1, 1, 1});
    w(0, 0, 0) = 7;
    w(1, 0, 0) = 255;
    w(2, 0, 0) = 65535;
    write_tiff(dir.file("w.tif"), w);
    TiffSlabReader in(dir.file("w.tif"));
    EXPECT_EQ(in.read_slab<std::uint8_t>(0, 1).values(), (std::vector<std::uint8_t>{7, 255, 255}));
    EXPECT_EQ(in.read_slab<float>(0, 1).values(), (std::vector<float>{7.f, 255.f, 65535.f}));
}

TEST(TiffSlabReader, ReadsAFolderOfSlicesInNaturalNameOrder) {
    ScratchDir dir("folder");
    const Spacing spacing{2.0, 2.0, 2.0};
    for (std::size_t k = 0; k < 12; ++k) {
        write_tiff(dir.file("slice_" + std::to_string(k + 1) + ".tif"), formula_volume<std::uint8_t>({6, 5, 1}, spacing, k));
    }
    test::write_bytes(dir.file("notes.txt"), {'h', 'i'});
    test::write_bytes(dir.file(".hidden.tif"), {'x'});
    const TiffStackInfo info = read_tiff_info(dir.path().string());
    EXPECT_EQ(info.dims, (Dims{6, 5, 12}));
    EXPECT_EQ(info.spacing, spacing);
    const auto v = read_tiff_as<std::uint8_t>(dir.path().string());
    EXPECT_EQ(test::first_difference(v, formula_volume<std::uint8_t>({6, 5, 12}, spacing)), -1);
    // Slabs across file boundaries too.
    TiffSlabReader in(dir.path().string());
    const auto slab = in.read_slab<std::uint8_t>(8, 3);
    EXPECT_EQ(test::first_difference(slab, formula_volume<std::uint8_t>({6, 5, 3}, spacing, 8)), -1);
}

TEST(TiffSlabReader, RefusesAFolderWithSlicesOfDifferentSizes) {
    ScratchDir dir("mixed");
    write_tiff(dir.file("a1.tif"), formula_volume<std::uint8_t>({6, 5, 1}, {1, 1, 1}));
    write_tiff(dir.file("a2.tif"), formula_volume<std::uint8_t>({7, 5, 1}, {1, 1, 1}));
    try {
        TiffSlabReader in(dir.path().string());
        FAIL() << "no error";
    } catch (const InvalidInput& e) {
        EXPECT_NE(std::string(e.what()).find("a2.tif is 7x5"), std::string::npos) << e.what();
    }
    ScratchDir empty("empty");
    EXPECT_THROW(TiffSlabReader(empty.path().string()), InvalidInput);
}

TEST(TiffCalibration, UnitsConvertToMicrometres) {
    EXPECT_EQ(detail::micrometres_per_unit("micron"), 1.0);
    EXPECT_EQ(detail::micrometres_per_unit("um"), 1.0);
    EXPECT_EQ(detail::micrometres_per_unit("\xC2\xB5m"), 1.0);  // µm
    EXPECT_EQ(detail::micrometres_per_unit("\xCE\xBCm"), 1.0);  // Greek mu
    EXPECT_EQ(detail::micrometres_per_unit("\xB5m"), 1.0);       // Latin-1 micro
    EXPECT_EQ(detail::micrometres_per_unit(" Micron "), 1.0);
    EXPECT_EQ(detail::micrometres_per_unit("mm"), 1000.0);
    EXPECT_EQ(detail::micrometres_per_unit("nm"), 1e-3);
    EXPECT_EQ(detail::micrometres_per_unit("pixel"), 0.0);
    EXPECT_EQ(detail::micrometres_per_unit(""), 0.0);
    EXPECT_EQ(detail::parse_imagej_description("ImageJ=1.53t\nunit=\\u00B5m\n").unit, "\xC2\xB5m");
}

TEST(TiffCalibration, ReadsUnitsFromTheDescriptionAndResolution) {
    ScratchDir dir("units");
    struct Case {
        std::string description;
        float xres;
        std::uint16_t resolution_unit;
        bool calibrated;
        double x_um, z_um;
    };
    const std::vector<Case> cases = {
        {"ImageJ=1.53t\nimages=2\nslices=2\nunit=mm\nspacing=0.006\n", 250.0f, RESUNIT_NONE, true, 4.0, 6.0},
        {"ImageJ=1.53t\nimages=2\nslices=2\nunit=nm\nspacing=1400\n", 1.0f / 700.0f, RESUNIT_NONE, true, 700e-3, 1.4},
        {"ImageJ=1.53t\nimages=2\nslices=2\nunit=um\n", 0.5f, RESUNIT_NONE, true, 2.0, 1.0},  // no spacing: 1 unit
        {"ImageJ=1.53t\nimages=2\nslices=2\nunit=pixel\n", 1.0f, RESUNIT_NONE, false, 1.0, 1.0},
        {"", 1000.0f, RESUNIT_CENTIMETER, true, 10.0, 10.0},  // z unknown: taken equal to x
        {"", 72.0f, RESUNIT_INCH, false, 1.0, 1.0},           // a writer's default dpi, not a size
        {"", 0.0f, RESUNIT_NONE, false, 1.0, 1.0},
    };
    for (std::size_t c = 0; c < cases.size(); ++c) {
        const Case& cs = cases[c];
        const std::string path = dir.file(std::string("unit").append(std::to_string(c)).append(".tif"));
        TIFFSetWarningHandler(nullptr);
        TIFF* t = TIFFOpen(path.c_str(), "w");
        ASSERT_NE(t, nullptr);
        for (int p = 0; p < 2; ++p) {
            TIFFSetField(t, TIFFTAG_IMAGEWIDTH, 4u);
            TIFFSetField(t, TIFFTAG_IMAGELENGTH, 2u);
            TIFFSetField(t, TIFFTAG_BITSPERSAMPLE, 8);
            TIFFSetField(t, TIFFTAG_SAMPLESPERPIXEL, 1);
            TIFFSetField(t, TIFFTAG_PHOTOMETRIC, PHOTOMETRIC_MINISBLACK);
            TIFFSetField(t, TIFFTAG_ROWSPERSTRIP, 2u);
            if (!cs.description.empty()) TIFFSetField(t, TIFFTAG_IMAGEDESCRIPTION, cs.description.c_str());
            if (cs.xres > 0) {
                TIFFSetField(t, TIFFTAG_XRESOLUTION, cs.xres);
                TIFFSetField(t, TIFFTAG_YRESOLUTION, cs.xres);
                TIFFSetField(t, TIFFTAG_RESOLUTIONUNIT, cs.resolution_unit);
            }
            unsigned char px[8] = {1, 2, 3, 4, 5, 6, 7, 8};
            TIFFWriteEncodedStrip(t, 0, px, 8);
            TIFFWriteDirectory(t);
        }
        TIFFClose(t);
        const TiffStackInfo info = read_tiff_info(path);
        EXPECT_EQ(info.has_calibration, cs.calibrated) << "case " << c;
        EXPECT_NEAR(info.spacing.x, cs.x_um, 1e-6 * cs.x_um) << "case " << c;
        EXPECT_NEAR(info.spacing.y, cs.x_um, 1e-6 * cs.x_um) << "case " << c;
        EXPECT_NEAR(info.spacing.z, cs.z_um, 1e-6 * cs.z_um) << "case " << c;
    }
}

TEST(TiffCalibration, RationalsGiveBackTheSpacingExactly) {
    for (double s : {0.7, 4.0, 0.35, 2.5, 1.0 / 3.0, 0.123456789, 1e-3, 2500.0, 6.25e-4, 3.14159}) {
        const auto [num, den] = detail::to_rational(1.0 / s);
        ASSERT_GT(num, 0u);
        ASSERT_GT(den, 0u);
        EXPECT_NEAR(double(den) / double(num), s, 1e-15 * s) << s;
    }
    const auto [n7, d7] = detail::to_rational(1.0 / 0.7);
    EXPECT_EQ(n7, 10u);
    EXPECT_EQ(d7, 7u);
}

TEST(TiffRead, ProgressIsReportedAndCancelStops) {
    ScratchDir dir("progress");
    const auto v = formula_volume<std::uint8_t>({16, 16, 8}, {1, 1, 1});
    write_tiff(dir.file("p.tif"), v);
    std::vector<double> seen;
    const Progress progress([&](double f, std::string_view) {
        seen.push_back(f);
        return true;
    }, "read");
    const AnyVolume back = read_tiff(dir.file("p.tif"), progress);
    EXPECT_EQ(test::first_difference(std::get<Volume<std::uint8_t>>(back), v), -1);
    ASSERT_GE(seen.size(), 2u);
    EXPECT_EQ(seen.front(), 0.0);
    EXPECT_EQ(seen.back(), 1.0);
    const Progress cancel([](double, std::string_view) { return false; }, "read");
    EXPECT_THROW(read_tiff_as<float>(dir.file("p.tif"), cancel), Cancelled);
}

template <class T>
class RawRoundTrip : public ::testing::Test {};
TYPED_TEST_SUITE(RawRoundTrip, VoxelTypes);

TYPED_TEST(RawRoundTrip, WritesLittleEndianAndReadsBack) {
    ScratchDir dir("raw");
    const auto v = formula_volume<TypeParam>({7, 5, 3}, {1, 2, 3});
    const std::string path = dir.file("v.raw");
    write_raw(path, v);
    EXPECT_EQ(test::fs::file_size(path), v.size() * sizeof(TypeParam));
    const auto bytes = test::read_bytes(path);
    TypeParam first{};
    std::memcpy(&first, bytes.data(), sizeof first);  // host is little-endian here
    EXPECT_EQ(first, v(0, 0, 0));
    const AnyVolume back = read_raw(path, {7, 5, 3}, voxel_type_of<TypeParam>(), {1, 2, 3});
    const auto& b = std::get<Volume<TypeParam>>(back);
    EXPECT_EQ(b.spacing(), (Spacing{1, 2, 3}));
    EXPECT_EQ(test::first_difference(b, v), -1);
}

TEST(RawIo, RefusesWrongSizesAndMissingFiles) {
    ScratchDir dir("rawerr");
    const auto v = formula_volume<std::uint8_t>({7, 5, 3}, {1, 1, 1});
    write_raw(dir.file("v.raw"), v);
    EXPECT_THROW(read_raw(dir.file("v.raw"), {7, 5, 4}, VoxelType::U8, {}), InvalidInput);
    EXPECT_THROW(read_raw(dir.file("v.raw"), {7, 5, 3}, VoxelType::U16, {}), InvalidInput);
    EXPECT_THROW(read_raw(dir.file("v.raw"), {0, 5, 3}, VoxelType::U8, {}), InvalidInput);
    EXPECT_THROW(read_raw(dir.file("v.raw"), {std::size_t(1) << 40, std::size_t(1) << 40, 1}, VoxelType::U8, {}),
                 InvalidInput);
    EXPECT_THROW(read_raw(dir.file("missing.raw"), {7, 5, 3}, VoxelType::U8, {}), IoError);
}

}  // namespace
}  // namespace tomodem
