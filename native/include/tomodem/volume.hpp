// Spacing-aware volumes and their TIFF / raw I/O.
//
// A volume is nx columns (x) by ny rows (y) by nz slices (z), stored x fastest.
// Voxel (i, j, k) has its centre at ((i+0.5)*sx, (j+0.5)*sy, (k+0.5)*sz) um
// (CONTRACT.md, ImageJ's convention). Slice 0 is the lowest (gravity is -z).
//
//   auto info = tomodem::read_tiff_info("tomogram.tif");
//   tomodem::TiffSlabReader in("tomogram.tif");
//   auto slab = in.read_slab<uint8_t>(k0, 64);   // 64 slices, never the whole stack
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <variant>
#include <vector>

#include "tomodem/error.hpp"
#include "tomodem/progress.hpp"

namespace tomodem {

enum class VoxelType { U8, U16, F32 };

std::string to_string(VoxelType t);
std::size_t voxel_bytes(VoxelType t);

template <class T>
constexpr VoxelType voxel_type_of();
template <>
constexpr VoxelType voxel_type_of<uint8_t>() { return VoxelType::U8; }
template <>
constexpr VoxelType voxel_type_of<uint16_t>() { return VoxelType::U16; }
template <>
constexpr VoxelType voxel_type_of<float>() { return VoxelType::F32; }

// Voxel size in micrometres.
struct Spacing {
    double x = 1.0, y = 1.0, z = 1.0;
    bool operator==(const Spacing&) const = default;
};

struct Dims {
    std::size_t nx = 0, ny = 0, nz = 0;
    std::size_t count() const { return nx * ny * nz; }
    std::size_t slice() const { return nx * ny; }
    bool operator==(const Dims&) const = default;
};

template <class T>
class Volume {
public:
    Volume() = default;
    Volume(Dims d, Spacing s = {}, T fill = T{}) : dims_(d), spacing_(s), data_(d.count(), fill) {}

    const Dims& dims() const { return dims_; }
    std::size_t nx() const { return dims_.nx; }
    std::size_t ny() const { return dims_.ny; }
    std::size_t nz() const { return dims_.nz; }
    const Spacing& spacing() const { return spacing_; }
    void set_spacing(Spacing s) { spacing_ = s; }

    std::size_t index(std::size_t i, std::size_t j, std::size_t k) const {
        return (k * dims_.ny + j) * dims_.nx + i;
    }
    T& operator()(std::size_t i, std::size_t j, std::size_t k) { return data_[index(i, j, k)]; }
    const T& operator()(std::size_t i, std::size_t j, std::size_t k) const { return data_[index(i, j, k)]; }

    T* data() { return data_.data(); }
    const T* data() const { return data_.data(); }
    T* slice(std::size_t k) { return data_.data() + k * dims_.slice(); }
    const T* slice(std::size_t k) const { return data_.data() + k * dims_.slice(); }
    std::vector<T>& values() { return data_; }
    const std::vector<T>& values() const { return data_; }
    std::size_t size() const { return data_.size(); }

    // Centre of voxel (i, j, k) in micrometres (CONTRACT.md).
    double x_um(double i) const { return (i + 0.5) * spacing_.x; }
    double y_um(double j) const { return (j + 0.5) * spacing_.y; }
    double z_um(double k) const { return (k + 0.5) * spacing_.z; }

private:
    Dims dims_;
    Spacing spacing_;
    std::vector<T> data_;
};

using AnyVolume = std::variant<Volume<uint8_t>, Volume<uint16_t>, Volume<float>>;

// What a TIFF stack holds, read from its first page header and ImageJ's
// description tag, without reading pixel data.
struct TiffStackInfo {
    Dims dims;
    VoxelType type = VoxelType::U8;
    Spacing spacing;            // from XResolution/YResolution and "spacing=" (um)
    bool has_calibration = false;  // a unit and resolution were present
    std::string unit;           // as written ("micron", "um", "mm", ...), empty if none
    bool imagej_contiguous = false;  // ImageJ's "images=N" layout (one header + contiguous data)
    // spacing.z came from the file ("spacing=", or an ImageJ stack's implied 1
    // unit); otherwise spacing.z = spacing.x (single images, non-ImageJ stacks).
    bool has_z_spacing = false;
};

TiffStackInfo read_tiff_info(const std::string& path);

// Streams a TIFF stack (or a folder of single-slice TIFFs in name order) slab by
// slab. Refuses compressed, tiled, RGB, 1-bit and mixed-size files with an
// InvalidInput naming the file and the reason; a truncated file is an IoError.
class TiffSlabReader {
public:
    explicit TiffSlabReader(const std::string& path);
    ~TiffSlabReader();
    TiffSlabReader(const TiffSlabReader&) = delete;
    TiffSlabReader& operator=(const TiffSlabReader&) = delete;

    const TiffStackInfo& info() const;

    // Reads slices [k0, k0 + count) as raw voxels of the file's own type into
    // out (count * nx * ny * voxel_bytes bytes).
    void read_raw(std::size_t k0, std::size_t count, void* out);

    // Reads slices [k0, k0+count) converted to T (no scaling: values are kept).
    template <class T>
    Volume<T> read_slab(std::size_t k0, std::size_t count);

    // Same, into `into`, whose storage is reused when its dims already match
    // (streaming a stack slab by slab then allocates once). Reads hold no
    // mutable state: several threads may read one reader at once.
    template <class T>
    void read_slab(std::size_t k0, std::size_t count, Volume<T>& into);

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

// Reads a whole stack in its own type.
AnyVolume read_tiff(const std::string& path);
// Same, reporting progress (and honouring cancel) slab by slab.
AnyVolume read_tiff(const std::string& path, const Progress& progress);

// Reads a whole stack converted to T (values kept, clamped for integers).
template <class T>
Volume<T> read_tiff_as(const std::string& path);
template <class T>
Volume<T> read_tiff_as(const std::string& path, const Progress& progress);

// Writes a calibrated stack slice by slice in ImageJ's own layout, to
// "<path>.partial.<pid>" first, renamed to path by finish(). A writer destroyed
// before finish() removes its partial file, so no truncated file is left under
// the requested name. Stacks over 4 GiB are written in ImageJ's contiguous
// large-stack layout, which ImageJ 1.53 opens.
class TiffStackWriter {
public:
    TiffStackWriter(const std::string& path, Dims dims, VoxelType type, Spacing spacing);
    ~TiffStackWriter();
    TiffStackWriter(const TiffStackWriter&) = delete;
    TiffStackWriter& operator=(const TiffStackWriter&) = delete;

    // Appends `count` slices of raw voxels of the writer's type.
    void write_raw(const void* data, std::size_t count);
    template <class T>
    void write_slices(const T* data, std::size_t count) {
        check_type(voxel_type_of<T>());
        write_raw(data, count);
    }
    std::size_t slices_written() const;
    void finish();

private:
    void check_type(VoxelType t) const;
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

template <class T>
void write_tiff(const std::string& path, const Volume<T>& v) {
    TiffStackWriter w(path, v.dims(), voxel_type_of<T>(), v.spacing());
    w.write_slices(v.data(), v.nz());
    w.finish();
}
void write_tiff(const std::string& path, const AnyVolume& v);

// Headerless raw: little-endian voxels, x fastest, explicit dimensions.
AnyVolume read_raw(const std::string& path, Dims dims, VoxelType type, Spacing spacing);
template <class T>
void write_raw(const std::string& path, const Volume<T>& v);

}  // namespace tomodem
