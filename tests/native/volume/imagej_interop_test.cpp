// Round trips against ImageJ 1.53t itself: ImageJFixtures.java (run headless
// with /usr/share/java/ij.jar) saves stacks with ImageJ's FileSaver, which
// TomoDEM must read voxel for voxel with their calibration; and it opens the
// stacks TomoDEM writes (both layouts) and dumps what ImageJ sees, which must
// equal what was written. Without java or ij.jar these tests fail: CI has both.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include "tomodem/volume.hpp"
#include "volume/tiff_format.hpp"
#include "volume/volume_test_support.hpp"

namespace tomodem {
namespace {

using test::formula_volume;
namespace fs = std::filesystem;

std::string shell_quote(const std::string& s) {
    std::string q = "'";
    for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
}

struct ImageJView {
    Dims dims;
    int bits = 0;
    Spacing spacing;
    std::string unit;
    std::string checksum;
    std::vector<char> raw;
};

// 64-bit FNV-1a of the little-endian voxel bytes, as ImageJFixtures computes it.
template <class T>
std::string fnv1a_hex(const Volume<T>& v) {
    std::uint64_t h = 0xcbf29ce484222325ull;
    const auto* p = reinterpret_cast<const unsigned char*>(v.data());  // host is little-endian
    for (std::size_t n = 0; n < v.size() * sizeof(T); ++n) h = (h ^ p[n]) * 0x100000001b3ull;
    char buf[24];
    std::snprintf(buf, sizeof buf, "%llx", static_cast<unsigned long long>(h));
    return buf;
}

// The fixture files, made once per build: ctest runs every test in its own
// process and each java start costs seconds, so the first process makes them
// under a lock in the build tree, keyed by this binary and the Java source, and
// the others reuse them.
class ImageJInterop : public ::testing::Test {
public:
    static void SetUpTestSuite() {
        error_ = new std::string;
        root_ = new fs::path;
        ij_jar_ = std::getenv("TOMODEM_IJ_JAR") ? std::getenv("TOMODEM_IJ_JAR") : "/usr/share/java/ij.jar";
        if (std::system("command -v java >/dev/null 2>&1") != 0) {
            *error_ = "java not found on PATH: the ImageJ round-trip tests need a JDK (openjdk-17-jdk)";
            return;
        }
        if (!fs::exists(ij_jar_)) {
            *error_ = ij_jar_ + " not found: install libij-java (or set TOMODEM_IJ_JAR)";
            return;
        }
        const fs::path base = fs::path(TOMODEM_BINARY_DIR) / "test_data";
        fs::create_directories(base);
        const std::string key = file_stamp("/proc/self/exe") + "_" + file_stamp(java_source());
        *root_ = base / ("volume_imagej_" + key);
        const int lock = ::open((base / "volume_imagej.lock").c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0644);
        if (lock < 0 || ::flock(lock, LOCK_EX) != 0) {
            *error_ = "cannot lock " + (base / "volume_imagej.lock").string();
            if (lock >= 0) ::close(lock);
            return;
        }
        if (!fs::exists(*root_ / "done")) make_fixtures(base);
        ::flock(lock, LOCK_UN);
        ::close(lock);
    }

    static void TearDownTestSuite() {
        delete root_;
        delete error_;
    }

protected:
    void SetUp() override { ASSERT_TRUE(error_->empty()) << *error_; }

    static std::string java_source() {
        return std::string(TOMODEM_SOURCE_DIR) + "/tests/native/volume/ImageJFixtures.java";
    }

    static std::string file_stamp(const std::string& path) {
        struct stat st {};
        if (::stat(path.c_str(), &st) != 0) return "0";
        return std::to_string(st.st_size) + "-" + std::to_string(st.st_mtim.tv_sec) + "-" +
               std::to_string(st.st_mtim.tv_nsec);
    }

    static void make_fixtures(const fs::path& base) {
        for (const auto& e : fs::directory_iterator(base))  // fixtures of older builds
            if (e.path().filename().string().rfind("volume_imagej_", 0) == 0) fs::remove_all(e.path());
        fs::create_directories(*root_ / "ij");
        fs::create_directories(*root_ / "ours");
        if (!run_java("write " + shell_quote((*root_ / "ij").string()))) return;

        // The stacks TomoDEM writes for ImageJ to read.
        write_tiff(ours("u8.tif"), formula_volume<std::uint8_t>({13, 7, 5}, {0.7, 0.35, 2.5}));
        write_tiff(ours("u16.tif"), formula_volume<std::uint16_t>({11, 6, 4}, {1.0 / 3.0, 0.5, 1.25}));
        write_tiff(ours("f32.tif"), formula_volume<float>({9, 5, 3}, {4.0, 4.0, 6.0}));
        write_tiff(ours("single.tif"), formula_volume<std::uint16_t>({10, 8, 1}, {3.0, 3.0, 5.0}));
        {
            detail::ScopedMultiIfdLimit limit(1024);  // the > 4 GiB layout, on 6 KB
            write_tiff(ours("large_layout.tif"), formula_volume<std::uint16_t>({23, 11, 12}, {2.0, 2.0, 2.5}));
        }
        std::string args = "read";
        for (const char* name : {"u8", "u16", "f32", "single", "large_layout"})
            args += " " + shell_quote(ours(std::string(name) + ".tif")) + " " + shell_quote(ours(name));
        if (!run_java(args)) return;
        std::ofstream(*root_ / "done") << "ok\n";
    }

    static std::string ij(const std::string& name) { return (*root_ / "ij" / name).string(); }
    static std::string ours(const std::string& name) { return (*root_ / "ours" / name).string(); }

    static bool run_java(const std::string& args) {
        const std::string src = java_source();
        const std::string log = (*root_ / "java.log").string();
        const std::string cmd = "timeout 300 java -Djava.awt.headless=true -cp " + shell_quote(ij_jar_) + " " +
                                shell_quote(src) + " " + args + " >" + shell_quote(log) + " 2>&1";
        if (std::system(cmd.c_str()) == 0) return true;
        std::ifstream in(log);
        std::stringstream ss;
        ss << in.rdbuf();
        *error_ = "ImageJ fixture failed: " + cmd + "\n" + ss.str();
        return false;
    }

    static ImageJView imagej_view(const std::string& name) {
        ImageJView v;
        std::ifstream txt(ours(name) + ".txt");
        txt >> v.dims.nx >> v.dims.ny >> v.dims.nz >> v.bits >> v.spacing.x >> v.spacing.y >> v.spacing.z >> v.unit >>
            v.checksum;
        v.raw = test::read_bytes(ours(name) + ".raw");
        return v;
    }

    static fs::path* root_;
    static std::string* error_;
    static std::string ij_jar_;
};

fs::path* ImageJInterop::root_ = nullptr;
std::string* ImageJInterop::error_ = nullptr;
std::string ImageJInterop::ij_jar_;

// The pixel size ImageJ's TiffEncoder stores for pixelWidth w: XResolution =
// (int)(1/w * scale) / scale, scale 10^6 (10^3 above 1000 pixels per unit),
// so ImageJ itself reads back 1 / that (1.5 -> 1.5000015, 700 nm -> 700.28 nm).
double imagej_stored(double w) {
    const double xscale = 1.0 / w;
    const double scale = xscale > 1000.0 ? 1000.0 : 1000000.0;
    return scale / std::trunc(xscale * scale);
}
Spacing imagej_stored(Spacing s, double um_per_unit = 1.0) {
    return {imagej_stored(s.x / um_per_unit) * um_per_unit, imagej_stored(s.y / um_per_unit) * um_per_unit, s.z};
}

void expect_spacing_near(const Spacing& got, const Spacing& want, double rel, const std::string& what) {
    EXPECT_NEAR(got.x, want.x, rel * want.x) << what;
    EXPECT_NEAR(got.y, want.y, rel * want.y) << what;
    EXPECT_NEAR(got.z, want.z, rel * want.z) << what;
}

template <class T>
void expect_formula(const std::string& path, Dims dims, Spacing spacing, bool calibrated = true) {
    const TiffStackInfo info = read_tiff_info(path);
    EXPECT_EQ(info.dims, dims) << path;
    EXPECT_EQ(info.type, voxel_type_of<T>()) << path;
    EXPECT_EQ(info.has_calibration, calibrated) << path;
    expect_spacing_near(info.spacing, spacing, 1e-13, path);
    const AnyVolume any = read_tiff(path);
    ASSERT_TRUE(std::holds_alternative<Volume<T>>(any)) << path;
    EXPECT_EQ(test::first_difference(std::get<Volume<T>>(any), formula_volume<T>(dims, spacing)), -1) << path;
    // And slab by slab, one slice at a time.
    TiffSlabReader in(path);
    for (std::size_t k = 0; k < dims.nz; ++k) {
        EXPECT_EQ(test::first_difference(in.read_slab<T>(k, 1), formula_volume<T>({dims.nx, dims.ny, 1}, spacing, k)), -1)
            << path << " slice " << k;
    }
}

TEST_F(ImageJInterop, ReadsStacksImageJWroteInEachType) {
    expect_formula<std::uint8_t>(ij("ij_u8.tif"), {13, 7, 5}, imagej_stored({0.7, 0.7, 2.5}));
    expect_formula<std::uint16_t>(ij("ij_u16.tif"), {11, 6, 4}, imagej_stored({0.5, 0.75, 1.25}));
    expect_formula<float>(ij("ij_f32.tif"), {9, 5, 3}, imagej_stored({4.0, 4.0, 4.0}));
    expect_formula<std::uint16_t>(ij("ij_u16_little_endian.tif"), {10, 9, 6}, imagej_stored({1.5, 1.5, 3.0}));
    expect_formula<float>(ij("ij_f32_little_endian.tif"), {8, 8, 4}, imagej_stored({0.25, 0.25, 0.5}));
    const TiffStackInfo info = read_tiff_info(ij("ij_u8.tif"));
    EXPECT_EQ(info.unit, "micron");
    EXPECT_TRUE(info.imagej_contiguous);
}

TEST_F(ImageJInterop, ReadsImageJCalibrationInOtherUnitsAndItsImpliedDepth) {
    expect_formula<std::uint8_t>(ij("ij_mm.tif"), {5, 4, 2}, imagej_stored({4.0, 4.0, 6.0}, 1000.0));
    expect_formula<std::uint16_t>(ij("ij_nm.tif"), {5, 4, 2}, imagej_stored({0.7, 0.7, 1.4}, 1e-3));
    // pixelDepth 1: ImageJ leaves spacing= out, meaning 1 unit.
    expect_formula<std::uint8_t>(ij("ij_depth1.tif"), {6, 4, 3}, imagej_stored({2.0, 2.0, 1.0}));
    EXPECT_TRUE(read_tiff_info(ij("ij_depth1.tif")).has_z_spacing);
    // A single image: no spacing= (z taken equal to x).
    const Spacing single = imagej_stored({3.0, 3.0, 3.0});
    expect_formula<std::uint8_t>(ij("ij_single.tif"), {10, 8, 1}, {single.x, single.y, single.x});
    expect_formula<std::uint8_t>(ij("ij_uncalibrated.tif"), {7, 3, 3}, {1.0, 1.0, 1.0}, false);
}

TEST_F(ImageJInterop, ReadsAFolderOfSlicesImageJWrote) {
    const Spacing s = imagej_stored({2.0, 2.0, 2.0});
    expect_formula<std::uint8_t>(ij("ij_folder"), {6, 5, 12}, {s.x, s.y, s.x});
}

template <class T>
void expect_imagej_sees(const ImageJView& v, const Volume<T>& written, int bits, const std::string& what) {
    EXPECT_EQ(v.dims, written.dims()) << what;
    EXPECT_EQ(v.bits, bits) << what;
    EXPECT_EQ(v.unit, "micron") << what;
    // TomoDEM writes exact rationals: ImageJ's double arithmetic on them is the only error.
    expect_spacing_near(v.spacing, written.spacing(), 1e-12, what);
    EXPECT_EQ(v.checksum, fnv1a_hex(written)) << what;
    ASSERT_EQ(v.raw.size(), written.size() * sizeof(T)) << what;
    for (std::size_t n = 0; n < written.size(); ++n) {
        T got;
        std::memcpy(&got, v.raw.data() + n * sizeof(T), sizeof(T));
        ASSERT_EQ(std::memcmp(&got, &written.data()[n], sizeof(T)), 0)
            << what << ": voxel " << n << " ImageJ reads " << +got << ", written " << +written.data()[n];
    }
}

TEST_F(ImageJInterop, ImageJReadsStacksTomoDEMWrote) {
    expect_imagej_sees(imagej_view("u8"), formula_volume<std::uint8_t>({13, 7, 5}, {0.7, 0.35, 2.5}), 8, "u8");
    expect_imagej_sees(imagej_view("u16"), formula_volume<std::uint16_t>({11, 6, 4}, {1.0 / 3.0, 0.5, 1.25}), 16, "u16");
    expect_imagej_sees(imagej_view("f32"), formula_volume<float>({9, 5, 3}, {4.0, 4.0, 6.0}), 32, "f32");
    expect_imagej_sees(imagej_view("single"), formula_volume<std::uint16_t>({10, 8, 1}, {3.0, 3.0, 5.0}), 16, "single");
}

TEST_F(ImageJInterop, ImageJReadsTheLargeStackLayoutTomoDEMWrote) {
    expect_imagej_sees(imagej_view("large_layout"), formula_volume<std::uint16_t>({23, 11, 12}, {2.0, 2.0, 2.5}), 16,
                       "large_layout");
    EXPECT_TRUE(read_tiff_info(ours("large_layout.tif")).imagej_contiguous);
}

TEST_F(ImageJInterop, ImageJStackSurvivesATomoDEMRoundTrip) {
    // ImageJ's file -> TomoDEM reads and rewrites it -> the same voxels and calibration.
    test::ScratchDir dir("again");
    const auto v = read_tiff_as<std::uint16_t>(ij("ij_u16.tif"));
    write_tiff(dir.file("again.tif"), v);
    const auto back = read_tiff_as<std::uint16_t>(dir.file("again.tif"));
    EXPECT_EQ(test::first_difference(back, v), -1);
    EXPECT_EQ(back.spacing(), v.spacing());
}

}  // namespace
}  // namespace tomodem
