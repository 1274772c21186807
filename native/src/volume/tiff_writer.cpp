// TIFF stack writing in ImageJ's own layout (ij/io/TiffEncoder): header, the
// first IFD, description and resolution rationals, then every slice
// uncompressed and back to back, then the IFDs of slices 2..N. The description
// says images=N, so ImageJ reads the slices as contiguous from the first strip,
// which they are; libtiff and other readers follow the IFDs to the same bytes.
// When the file would pass 4 GiB the per-slice IFDs are left out (their 32-bit
// offsets would overflow): ImageJ writes and reads such stacks as one IFD plus
// contiguous data, and ImageJ 1.53t cannot open BigTIFF.
#include <fcntl.h>
#include <unistd.h>

#include <bit>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "tomodem/signal_cleanup.hpp"
#include "tomodem/volume.hpp"
#include "volume/tiff_format.hpp"

namespace tomodem {

namespace {

constexpr std::uint16_t kTypeAscii = 2, kTypeShort = 3, kTypeLong = 4, kTypeRational = 5;
constexpr std::size_t kEntries = 15;
constexpr std::size_t kIfdBytes = 2 + kEntries * 12 + 4;

void put16(std::vector<unsigned char>& b, std::uint16_t v) {
    b.push_back(v & 0xFF);
    b.push_back(v >> 8);
}
void put32(std::vector<unsigned char>& b, std::uint32_t v) {
    for (int i = 0; i < 4; ++i) b.push_back((v >> (8 * i)) & 0xFF);
}

struct Layout {
    std::uint32_t width = 0, height = 0;
    std::uint16_t bits = 8, sample_format = 1;
    std::uint32_t slice_bytes = 0;
    std::uint32_t description_offset = 0, description_count = 0;
    std::uint32_t xres_offset = 0, yres_offset = 0;
};

void put_entry(std::vector<unsigned char>& b, std::uint16_t tag, std::uint16_t type, std::uint32_t count,
               std::uint32_t value) {
    put16(b, tag);
    put16(b, type);
    put32(b, count);
    if (type == kTypeShort && count == 1) {
        put16(b, static_cast<std::uint16_t>(value));
        put16(b, 0);
    } else {
        put32(b, value);
    }
}

// One IFD (little-endian); every slice's IFD shares the first one's
// description and rationals, as ImageJ's do.
void put_ifd(std::vector<unsigned char>& b, const Layout& l, std::uint32_t strip_offset, std::uint32_t next_ifd) {
    put16(b, kEntries);
    put_entry(b, 254, kTypeLong, 1, 0);                // NewSubfileType
    put_entry(b, 256, kTypeLong, 1, l.width);          // ImageWidth
    put_entry(b, 257, kTypeLong, 1, l.height);         // ImageLength
    put_entry(b, 258, kTypeShort, 1, l.bits);          // BitsPerSample
    put_entry(b, 259, kTypeShort, 1, 1);               // Compression: none
    put_entry(b, 262, kTypeShort, 1, 1);               // Photometric: BlackIsZero
    put_entry(b, 270, kTypeAscii, l.description_count, l.description_offset);
    put_entry(b, 273, kTypeLong, 1, strip_offset);     // StripOffsets
    put_entry(b, 277, kTypeShort, 1, 1);               // SamplesPerPixel
    put_entry(b, 278, kTypeLong, 1, l.height);         // RowsPerStrip: one strip
    put_entry(b, 279, kTypeLong, 1, l.slice_bytes);    // StripByteCounts
    put_entry(b, 282, kTypeRational, 1, l.xres_offset);
    put_entry(b, 283, kTypeRational, 1, l.yres_offset);
    put_entry(b, 296, kTypeShort, 1, 1);               // ResolutionUnit: none (unit in the description)
    put_entry(b, 339, kTypeShort, 1, l.sample_format); // SampleFormat
    put32(b, next_ifd);
}

}  // namespace

struct TiffStackWriter::Impl {
    std::string path, partial;
    Dims dims;
    VoxelType type = VoxelType::U8;
    Layout layout;
    std::uint64_t image_offset = 0;
    std::uint64_t image_end = 0;  // after the last slice, padded to even
    bool per_slice_ifds = true;
    int fd = -1;
    std::size_t written = 0;
    bool finished = false;
    PartialFileGuard cleanup;  // a SIGTERM of the CLI removes the partial file
};

TiffStackWriter::TiffStackWriter(const std::string& path, Dims dims, VoxelType type, Spacing spacing)
    : impl_(std::make_unique<Impl>()) {
    Impl& m = *impl_;
    m.path = path;
    m.partial = path + ".partial." + std::to_string(::getpid());  // two writers never share it
    m.dims = dims;
    m.type = type;
    if (dims.nx == 0 || dims.ny == 0 || dims.nz == 0) {
        throw InvalidInput(path + ": cannot write an empty stack (" + std::to_string(dims.nx) + "x" +
                           std::to_string(dims.ny) + "x" + std::to_string(dims.nz) + ")");
    }
    // ImageJ holds a slice in one Java array (< 2^31 voxels); a strip's byte
    // count is 32-bit.
    const std::size_t slice_voxels = detail::checked_mul(dims.nx, dims.ny, path + ": slice size overflows");
    const std::size_t slice_bytes = detail::checked_mul(slice_voxels, voxel_bytes(type), path + ": slice size overflows");
    if (slice_voxels >= (std::size_t{1} << 31) || slice_bytes > 0xFFFFFFFFull) {
        throw InvalidInput(path + ": a " + std::to_string(dims.nx) + "x" + std::to_string(dims.ny) +
                           " slice is too large for a TIFF stack that ImageJ can open (under 2^31 voxels per slice)");
    }
    for (double s : {spacing.x, spacing.y, spacing.z}) {
        if (!(s > 0.0) || !std::isfinite(s)) {
            throw InvalidInput(path + ": voxel size must be positive and finite, got " + std::to_string(s) + " um");
        }
    }
    detail::checked_mul(slice_bytes, dims.nz, path + ": stack size overflows");

    Layout& l = m.layout;
    l.width = static_cast<std::uint32_t>(dims.nx);
    l.height = static_cast<std::uint32_t>(dims.ny);
    l.bits = static_cast<std::uint16_t>(8 * voxel_bytes(type));
    l.sample_format = type == VoxelType::F32 ? 3 : 1;
    l.slice_bytes = static_cast<std::uint32_t>(slice_bytes);

    const std::string description = detail::imagej_description(dims.nz, spacing.z);
    l.description_offset = 8 + kIfdBytes;
    l.description_count = static_cast<std::uint32_t>(description.size() + 1);
    std::uint32_t at = l.description_offset + l.description_count;
    at += at & 1;
    l.xres_offset = at;
    l.yres_offset = at + 8;
    m.image_offset = at + 16;
    m.image_end = m.image_offset + std::uint64_t(slice_bytes) * dims.nz;
    m.image_end += m.image_end & 1;  // IFDs start on a word boundary
    const std::uint64_t total = m.image_end + (dims.nz - 1) * kIfdBytes;
    m.per_slice_ifds = total <= detail::multi_ifd_limit_bytes();

    std::vector<unsigned char> head;
    head.reserve(m.image_offset);
    head.insert(head.end(), {'I', 'I', 42, 0});
    put32(head, 8);
    const std::uint32_t next = (dims.nz > 1 && m.per_slice_ifds) ? static_cast<std::uint32_t>(m.image_end) : 0;
    put_ifd(head, l, static_cast<std::uint32_t>(m.image_offset), next);
    head.insert(head.end(), description.begin(), description.end());
    head.push_back(0);
    if (head.size() & 1) head.push_back(0);
    const auto [xn, xd] = detail::to_rational(1.0 / spacing.x);
    const auto [yn, yd] = detail::to_rational(1.0 / spacing.y);
    put32(head, xn);
    put32(head, xd);
    put32(head, yn);
    put32(head, yd);

    m.cleanup.watch(m.partial);
    m.fd = ::open(m.partial.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (m.fd < 0) throw IoError(m.partial + ": cannot create: " + detail::errno_text());
    detail::write_all(m.fd, head.data(), head.size(), m.partial);
}

TiffStackWriter::~TiffStackWriter() {
    if (!impl_) return;
    if (impl_->fd >= 0) ::close(impl_->fd);
    if (!impl_->finished) ::unlink(impl_->partial.c_str());
}

void TiffStackWriter::check_type(VoxelType t) const {
    if (t != impl_->type) {
        throw InvalidInput(impl_->path + ": the stack is " + to_string(impl_->type) + ", the slices given are " +
                           to_string(t));
    }
}

std::size_t TiffStackWriter::slices_written() const { return impl_->written; }

void TiffStackWriter::write_raw(const void* data, std::size_t count) {
    Impl& m = *impl_;
    if (m.finished || m.fd < 0) throw InvalidInput(m.path + ": slices written after finish()");
    if (count > m.dims.nz - m.written) {
        throw InvalidInput(m.path + ": " + std::to_string(m.written + count) + " slices written to a stack of " +
                           std::to_string(m.dims.nz));
    }
    const std::size_t bytes = count * m.layout.slice_bytes;
    if constexpr (std::endian::native == std::endian::little) {
        detail::write_all(m.fd, data, bytes, m.partial);
    } else {
        const std::size_t vb = voxel_bytes(m.type);
        std::vector<char> buf(m.layout.slice_bytes);
        for (std::size_t k = 0; k < count; ++k) {
            std::memcpy(buf.data(), static_cast<const char*>(data) + k * buf.size(), buf.size());
            detail::byte_swap(buf.data(), buf.size() / vb, vb);
            detail::write_all(m.fd, buf.data(), buf.size(), m.partial);
        }
    }
    m.written += count;
}

void TiffStackWriter::finish() {
    Impl& m = *impl_;
    if (m.finished) return;
    if (m.fd < 0) throw IoError(m.partial + ": writer is in a failed state");
    if (m.written != m.dims.nz) {
        throw InvalidInput(m.path + ": finish() after " + std::to_string(m.written) + " of " +
                           std::to_string(m.dims.nz) + " slices");
    }
    std::vector<unsigned char> tail;
    const std::uint64_t data_end = m.image_offset + std::uint64_t(m.layout.slice_bytes) * m.dims.nz;
    if (m.image_end != data_end) tail.push_back(0);
    if (m.per_slice_ifds) {
        constexpr std::size_t kBatch = 4096;
        tail.reserve(tail.size() + kBatch * kIfdBytes);
        for (std::size_t k = 1; k < m.dims.nz; ++k) {
            const std::uint64_t here = m.image_end + (k - 1) * kIfdBytes;
            const std::uint32_t next = k + 1 < m.dims.nz ? static_cast<std::uint32_t>(here + kIfdBytes) : 0;
            put_ifd(tail, m.layout, static_cast<std::uint32_t>(m.image_offset + k * std::uint64_t(m.layout.slice_bytes)),
                    next);
            if (tail.size() >= kBatch * kIfdBytes) {
                detail::write_all(m.fd, tail.data(), tail.size(), m.partial);
                tail.clear();
            }
        }
    }
    detail::write_all(m.fd, tail.data(), tail.size(), m.partial);
    const int fd = std::exchange(m.fd, -1);
    if (::close(fd) != 0) throw IoError(m.partial + ": write failed on close: " + detail::errno_text());
    if (::rename(m.partial.c_str(), m.path.c_str()) != 0) {
        throw IoError(m.path + ": cannot rename " + m.partial + " to it: " + detail::errno_text());
    }
    m.finished = true;
    m.cleanup.release();
}

}  // namespace tomodem
