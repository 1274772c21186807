// Whole-volume TIFF reads on top of TiffSlabReader, and headerless raw I/O.
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cstdio>

#include "tomodem/signal_cleanup.hpp"
#include "tomodem/volume.hpp"
#include "volume/tiff_format.hpp"

namespace tomodem {

std::string to_string(VoxelType t) {
    switch (t) {
        case VoxelType::U8: return "8-bit";
        case VoxelType::U16: return "16-bit";
        case VoxelType::F32: return "32-bit float";
    }
    return "unknown";
}

std::size_t voxel_bytes(VoxelType t) {
    switch (t) {
        case VoxelType::U8: return 1;
        case VoxelType::U16: return 2;
        case VoxelType::F32: return 4;
    }
    return 0;
}

namespace {

// Slices per read when reporting progress: about 64 MiB at a time.
std::size_t slab_slices(const TiffStackInfo& info) {
    const std::size_t slice = std::max<std::size_t>(1, info.dims.slice() * voxel_bytes(info.type));
    return std::clamp<std::size_t>((std::size_t{64} << 20) / slice, 1, std::max<std::size_t>(1, info.dims.nz));
}

template <class T>
Volume<T> read_whole(TiffSlabReader& in, const Progress* progress) {
    const TiffStackInfo& info = in.info();
    if (!progress) return in.read_slab<T>(0, info.dims.nz);
    Volume<T> v(info.dims, info.spacing);
    const std::size_t step = slab_slices(info);
    progress->report(0.0);
    for (std::size_t k = 0; k < info.dims.nz; k += step) {
        const std::size_t n = std::min(step, info.dims.nz - k);
        if (info.type == voxel_type_of<T>()) {
            in.read_raw(k, n, v.slice(k));
        } else {
            Volume<T> slab = in.read_slab<T>(k, n);
            std::copy(slab.values().begin(), slab.values().end(), v.slice(k));
        }
        progress->report(double(k + n) / double(info.dims.nz));
    }
    return v;
}

AnyVolume read_any(const std::string& path, const Progress* progress) {
    TiffSlabReader in(path);
    switch (in.info().type) {
        case VoxelType::U8: return read_whole<std::uint8_t>(in, progress);
        case VoxelType::U16: return read_whole<std::uint16_t>(in, progress);
        case VoxelType::F32: return read_whole<float>(in, progress);
    }
    throw InvalidInput(path + ": unknown voxel type");
}

}  // namespace

AnyVolume read_tiff(const std::string& path) { return read_any(path, nullptr); }
AnyVolume read_tiff(const std::string& path, const Progress& progress) { return read_any(path, &progress); }

template <class T>
Volume<T> read_tiff_as(const std::string& path) {
    TiffSlabReader in(path);
    return read_whole<T>(in, nullptr);
}

template <class T>
Volume<T> read_tiff_as(const std::string& path, const Progress& progress) {
    TiffSlabReader in(path);
    return read_whole<T>(in, &progress);
}

template Volume<std::uint8_t> read_tiff_as<std::uint8_t>(const std::string&);
template Volume<std::uint16_t> read_tiff_as<std::uint16_t>(const std::string&);
template Volume<float> read_tiff_as<float>(const std::string&);
template Volume<std::uint8_t> read_tiff_as<std::uint8_t>(const std::string&, const Progress&);
template Volume<std::uint16_t> read_tiff_as<std::uint16_t>(const std::string&, const Progress&);
template Volume<float> read_tiff_as<float>(const std::string&, const Progress&);

void write_tiff(const std::string& path, const AnyVolume& v) {
    std::visit([&](const auto& vol) { write_tiff(path, vol); }, v);
}

namespace {

template <class T>
Volume<T> read_raw_as(const std::string& path, Dims dims, Spacing spacing) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) throw IoError(path + ": cannot open: " + detail::errno_text());
    struct Closer {
        int fd;
        ~Closer() { ::close(fd); }
    } closer{fd};
    if (dims.nx == 0 || dims.ny == 0 || dims.nz == 0) {
        throw InvalidInput(path + ": raw dimensions must be positive, got " + std::to_string(dims.nx) + "x" +
                           std::to_string(dims.ny) + "x" + std::to_string(dims.nz));
    }
    const std::size_t bytes = detail::checked_mul(
        detail::checked_mul(dims.nx, dims.ny, path + ": raw dimensions overflow"),
        detail::checked_mul(dims.nz, sizeof(T), path + ": raw dimensions overflow"), path + ": raw dimensions overflow");
    const std::uint64_t size = detail::file_size(fd, path);
    if (size != bytes) {
        throw InvalidInput(path + ": raw file has " + std::to_string(size) + " bytes, but " + std::to_string(dims.nx) +
                           "x" + std::to_string(dims.ny) + "x" + std::to_string(dims.nz) + " " +
                           to_string(voxel_type_of<T>()) + " voxels need " + std::to_string(bytes));
    }
    Volume<T> v(dims, spacing);
    detail::pread_all(fd, v.data(), bytes, 0, path);
    if constexpr (std::endian::native == std::endian::big) detail::byte_swap(v.data(), v.size(), sizeof(T));
    return v;
}

}  // namespace

AnyVolume read_raw(const std::string& path, Dims dims, VoxelType type, Spacing spacing) {
    switch (type) {
        case VoxelType::U8: return read_raw_as<std::uint8_t>(path, dims, spacing);
        case VoxelType::U16: return read_raw_as<std::uint16_t>(path, dims, spacing);
        case VoxelType::F32: return read_raw_as<float>(path, dims, spacing);
    }
    throw InvalidInput(path + ": unknown voxel type");
}

template <class T>
void write_raw(const std::string& path, const Volume<T>& v) {
    const std::string partial = path + ".partial." + std::to_string(::getpid());
    const PartialFileGuard guard(partial);
    const int fd = ::open(partial.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) throw IoError(partial + ": cannot create: " + detail::errno_text());
    try {
        if constexpr (std::endian::native == std::endian::little) {
            detail::write_all(fd, v.data(), v.size() * sizeof(T), partial);
        } else {
            std::vector<T> copy(v.values());
            detail::byte_swap(copy.data(), copy.size(), sizeof(T));
            detail::write_all(fd, copy.data(), copy.size() * sizeof(T), partial);
        }
    } catch (...) {
        ::close(fd);
        ::unlink(partial.c_str());
        throw;
    }
    if (::close(fd) != 0) {
        ::unlink(partial.c_str());
        throw IoError(partial + ": write failed on close: " + detail::errno_text());
    }
    if (::rename(partial.c_str(), path.c_str()) != 0) {
        ::unlink(partial.c_str());
        throw IoError(path + ": cannot rename " + partial + " to it: " + detail::errno_text());
    }
}

template void write_raw<std::uint8_t>(const std::string&, const Volume<std::uint8_t>&);
template void write_raw<std::uint16_t>(const std::string&, const Volume<std::uint16_t>&);
template void write_raw<float>(const std::string&, const Volume<float>&);

}  // namespace tomodem
