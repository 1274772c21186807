// Internals of the volume concern shared by the TIFF reader, the TIFF writer and
// the raw I/O: ImageJ's description tag, length units, exact resolution
// rationals, whole-buffer POSIX I/O and voxel conversion.
//
// ImageJ (ij/io/TiffDecoder, FileSaver.getDescriptionString) keeps a stack's
// calibration in the ImageDescription tag, "ImageJ=1.53t\nimages=N\nslices=N\n
// unit=micron\nspacing=SZ\nloop=false\n", and XResolution/YResolution =
// pixels per unit. When a description starting with "ImageJ" says images=N > 1,
// ImageJ reads only the first IFD and takes the N slices as contiguous from the
// first strip offset; every later IFD is ignored.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>

#include "tomodem/volume.hpp"

namespace tomodem::detail {

// Above this file size the writer gives the stack one IFD plus contiguous data
// (ImageJ's own layout for stacks over 4 GiB) instead of one IFD per slice,
// whose offsets would no longer fit in 32 bits. Tests lower it to exercise the
// large-stack layout on a few kilobytes.
std::uint64_t multi_ifd_limit_bytes();

class ScopedMultiIfdLimit {
public:
    explicit ScopedMultiIfdLimit(std::uint64_t bytes);
    ~ScopedMultiIfdLimit();
    ScopedMultiIfdLimit(const ScopedMultiIfdLimit&) = delete;
    ScopedMultiIfdLimit& operator=(const ScopedMultiIfdLimit&) = delete;

private:
    std::uint64_t saved_;
};

struct ImageJDescription {
    bool from_imagej = false;  // starts with "ImageJ"
    std::size_t images = 0;    // 0 when absent
    std::size_t channels = 1, slices = 1, frames = 1;
    std::string unit;          // unescaped ("\u00B5m" -> UTF-8 "µm"), empty if absent
    bool has_spacing = false;
    double spacing = 1.0;      // in `unit`
};

ImageJDescription parse_imagej_description(const std::string& text);

// The description TomoDEM writes (ImageJ's own keys and order).
std::string imagej_description(std::size_t nz, double spacing_z_um);

// Micrometres per unit for a length unit as ImageJ writes it ("micron", "um",
// "µm", "mm", "nm", "cm", "m", "inch", ...); 0 for "pixel", empty or unknown.
double micrometres_per_unit(const std::string& unit);

// A rational num/den (both < 2^32) equal to value, or the closest one, so that
// 1/spacing written as XResolution reads back as the same double.
std::pair<std::uint32_t, std::uint32_t> to_rational(double value);

// Whole-buffer POSIX I/O; every failure is an IoError naming `path`.
void pread_all(int fd, void* buf, std::size_t n, std::uint64_t offset, const std::string& path);
void write_all(int fd, const void* buf, std::size_t n, const std::string& path);
std::uint64_t file_size(int fd, const std::string& path);
std::string errno_text();

// a * b, or InvalidInput(what) on overflow.
std::size_t checked_mul(std::size_t a, std::size_t b, const std::string& what);

// Reverses the byte order of n voxels of `bytes` bytes each, in place.
void byte_swap(void* data, std::size_t n, std::size_t bytes);

// Converts n voxels of type `from` to T, keeping values: integers are clamped
// to T's range, floats are rounded to the nearest integer first, NaN -> 0.
template <class T>
void convert_voxels(const void* src, VoxelType from, std::size_t n, T* dst);

}  // namespace tomodem::detail
