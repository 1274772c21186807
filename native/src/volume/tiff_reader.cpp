// TIFF stack reading: libtiff parses and checks every page header (opened with
// mode "rm": no memory mapping, so a 5 GB stack costs no address space), and
// the pixel data of uncompressed strips is then read with pread straight into
// the caller's buffer, slab by slab. ImageJ's large-stack layout (one IFD,
// description "images=N", slices contiguous after the first strip) has no page
// headers for libtiff to find, so it is located the way ImageJ's TiffDecoder
// does it.
#include <dirent.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <tiffio.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstring>
#include <optional>

#include "tomodem/volume.hpp"
#include "volume/tiff_format.hpp"

namespace tomodem {

namespace {

using detail::checked_mul;

struct Strip {
    std::uint64_t offset = 0;
    std::uint64_t bytes = 0;
};

// One slice of the stack: contiguous at `offset` when strip_count == 0, else
// strips [strip_begin, strip_begin + strip_count) of the reader's strip table.
struct Page {
    std::uint32_t file = 0;
    std::uint64_t offset = 0;
    std::uint32_t strip_begin = 0, strip_count = 0;
};

struct SourceFile {
    std::string path;
    bool swap = false;  // file byte order differs from the host's
};

// What one TIFF file contributes.
struct FileScan {
    std::string path;
    bool swap = false;
    std::uint64_t size = 0;
    std::uint32_t width = 0, height = 0;
    VoxelType type = VoxelType::U8;
    std::vector<Page> pages;  // page.file not yet set
    std::vector<Strip> strips;
    std::string description;
    double xres = 0.0, yres = 0.0;  // pixels per unit, 0 if absent
    std::uint16_t resolution_unit = RESUNIT_NONE;
    bool imagej_contiguous = false;
    detail::ImageJDescription imagej;
};

// libtiff reports through per-handle callbacks (libtiff >= 4.5), so nothing
// reaches stderr and concurrent readers do not share state. Warnings (ImageJ's
// private tags 50838/50839 among them) are dropped; errors are kept for the
// exception.
struct TiffMessages {
    std::string errors;
};

int on_tiff_error(TIFF*, void* user, const char* module, const char* fmt, va_list ap) {
    auto* m = static_cast<TiffMessages*>(user);
    char buf[512];
    std::vsnprintf(buf, sizeof buf, fmt, ap);
    if (!m->errors.empty()) m->errors += "; ";
    if (module && *module) m->errors += std::string(module) + ": ";
    m->errors += buf;
    return 1;
}

int on_tiff_warning(TIFF*, void*, const char*, const char*, va_list) { return 1; }

class TiffHandle {
public:
    TiffHandle(const std::string& path, TiffMessages& messages) {
        TIFFOpenOptions* opts = TIFFOpenOptionsAlloc();
        TIFFOpenOptionsSetErrorHandlerExtR(opts, on_tiff_error, &messages);
        TIFFOpenOptionsSetWarningHandlerExtR(opts, on_tiff_warning, &messages);
        // Guards libtiff's own allocations (strip tables) against absurd headers.
        TIFFOpenOptionsSetMaxSingleMemAlloc(opts, tmsize_t{256} << 20);
        tif_ = TIFFOpenExt(path.c_str(), "rm", opts);
        TIFFOpenOptionsFree(opts);
    }
    ~TiffHandle() {
        if (tif_) TIFFClose(tif_);
    }
    TiffHandle(const TiffHandle&) = delete;
    TiffHandle& operator=(const TiffHandle&) = delete;
    TIFF* get() const { return tif_; }

private:
    TIFF* tif_ = nullptr;
};

class Fd {
public:
    Fd() = default;
    explicit Fd(int fd) : fd_(fd) {}
    Fd(Fd&& o) noexcept : fd_(std::exchange(o.fd_, -1)) {}
    Fd& operator=(Fd&& o) noexcept {
        if (this != &o) {
            reset();
            fd_ = std::exchange(o.fd_, -1);
        }
        return *this;
    }
    ~Fd() { reset(); }
    void reset() {
        if (fd_ >= 0) ::close(fd_);
        fd_ = -1;
    }
    int get() const { return fd_; }

private:
    int fd_ = -1;
};

Fd open_for_reading(const std::string& path) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) throw IoError(path + ": cannot open: " + detail::errno_text());
    return Fd(fd);
}

std::string compression_name(std::uint16_t c) {
    switch (c) {
        case COMPRESSION_CCITTRLE:
        case COMPRESSION_CCITTFAX3:
        case COMPRESSION_CCITTFAX4: return "CCITT fax";
        case COMPRESSION_LZW: return "LZW";
        case COMPRESSION_OJPEG:
        case COMPRESSION_JPEG: return "JPEG";
        case COMPRESSION_ADOBE_DEFLATE:
        case COMPRESSION_DEFLATE: return "Deflate/ZIP";
        case COMPRESSION_PACKBITS: return "PackBits";
        case COMPRESSION_LZMA: return "LZMA";
        case COMPRESSION_ZSTD: return "Zstandard";
        case COMPRESSION_WEBP: return "WebP";
        default: return "compression scheme " + std::to_string(c);
    }
}

std::string sample_name(std::uint16_t bps, std::uint16_t format) {
    const std::string bits = std::to_string(bps) + "-bit";
    switch (format) {
        case SAMPLEFORMAT_UINT: return bits + " unsigned integer";
        case SAMPLEFORMAT_INT: return "signed " + bits + " integer";
        case SAMPLEFORMAT_IEEEFP: return bits + " float";
        default: return bits + " (sample format " + std::to_string(format) + ")";
    }
}

std::string human_bytes(std::uint64_t b) {
    char buf[64];
    if (b >= (1ull << 30))
        std::snprintf(buf, sizeof buf, "%.1f GiB", double(b) / double(1ull << 30));
    else if (b >= (1ull << 20))
        std::snprintf(buf, sizeof buf, "%.1f MiB", double(b) / double(1ull << 20));
    else
        std::snprintf(buf, sizeof buf, "%llu bytes", static_cast<unsigned long long>(b));
    return buf;
}

// The few header fields read without libtiff: the exact XResolution /
// YResolution rationals (libtiff returns them as float, which would turn a
// 0.7 um voxel into 0.70000000298 um) and the next-IFD pointer of a page (to
// tell a truncated file from a corrupt one when libtiff loses the chain).
class RawHeader {
public:
    RawHeader(int fd, std::uint64_t size, const std::string& path) : fd_(fd), size_(size), path_(path) {
        unsigned char head[16] = {};
        if (size < 16) return;
        detail::pread_all(fd, head, sizeof head, 0, path);
        le_ = head[0] == 'I';
        big_ = u16(head + 2) == 43;
        first_ifd_ = big_ ? u64(head + 8) : u32(head + 4);
        ok_ = true;
    }
    bool ok() const { return ok_; }
    std::uint64_t first_ifd() const { return first_ifd_; }

    // Offset of the IFD after the one at `ifd`, or nullopt if unreadable.
    std::optional<std::uint64_t> next_ifd(std::uint64_t ifd) const {
        const auto n = entry_count(ifd);
        if (!n) return std::nullopt;
        const std::uint64_t at = ifd + count_bytes() + *n * entry_bytes();
        unsigned char v[8];
        if (at + (big_ ? 8 : 4) > size_) return std::nullopt;
        detail::pread_all(fd_, v, big_ ? 8 : 4, at, path_);
        return big_ ? u64(v) : u32(v);
    }

    // Pixels per unit from the RATIONAL XResolution / YResolution of `ifd`.
    std::pair<double, double> resolution(std::uint64_t ifd) const {
        std::pair<double, double> r{0.0, 0.0};
        const auto n = entry_count(ifd);
        if (!n || *n > 4096) return r;
        std::vector<unsigned char> entries(*n * entry_bytes());
        if (ifd + count_bytes() + entries.size() > size_) return r;
        detail::pread_all(fd_, entries.data(), entries.size(), ifd + count_bytes(), path_);
        for (std::uint64_t e = 0; e < *n; ++e) {
            const unsigned char* p = entries.data() + e * entry_bytes();
            const std::uint64_t tag = u16(p), type = u16(p + 2);
            if ((tag != TIFFTAG_XRESOLUTION && tag != TIFFTAG_YRESOLUTION) || type != TIFF_RATIONAL) continue;
            unsigned char v[8];
            if (big_) {
                std::memcpy(v, p + 12, 8);  // 8 bytes fit in a BigTIFF entry
            } else {
                const std::uint64_t at = u32(p + 8);
                if (at + 8 > size_) continue;
                detail::pread_all(fd_, v, 8, at, path_);
            }
            const double num = double(u32(v)), den = double(u32(v + 4));
            if (num <= 0.0 || den <= 0.0) continue;
            (tag == TIFFTAG_XRESOLUTION ? r.first : r.second) = num / den;
        }
        return r;
    }

private:
    std::size_t count_bytes() const { return big_ ? 8 : 2; }
    std::size_t entry_bytes() const { return big_ ? 20 : 12; }
    std::optional<std::uint64_t> entry_count(std::uint64_t ifd) const {
        if (!ok_ || ifd < 8 || ifd + count_bytes() > size_) return std::nullopt;
        unsigned char c[8];
        detail::pread_all(fd_, c, count_bytes(), ifd, path_);
        return big_ ? u64(c) : u16(c);
    }
    std::uint64_t u16(const unsigned char* p) const {
        return le_ ? (p[0] | (p[1] << 8)) : ((p[0] << 8) | p[1]);
    }
    std::uint64_t u32(const unsigned char* p) const {
        return le_ ? (std::uint64_t(p[0]) | (std::uint64_t(p[1]) << 8) | (std::uint64_t(p[2]) << 16) |
                      (std::uint64_t(p[3]) << 24))
                   : ((std::uint64_t(p[0]) << 24) | (std::uint64_t(p[1]) << 16) | (std::uint64_t(p[2]) << 8) |
                      std::uint64_t(p[3]));
    }
    std::uint64_t u64(const unsigned char* p) const {
        return le_ ? (u32(p) | (u32(p + 4) << 32)) : ((u32(p) << 32) | u32(p + 4));
    }

    int fd_;
    std::uint64_t size_;
    const std::string& path_;
    bool le_ = true, big_ = false, ok_ = false;
    std::uint64_t first_ifd_ = 0;
};

[[noreturn]] void throw_truncated(const FileScan& s, std::size_t page, std::uint64_t end) {
    throw IoError(s.path + ": truncated: page " + std::to_string(page + 1) + " needs pixel data up to byte " +
                  std::to_string(end) + " but the file has " + std::to_string(s.size) + " bytes");
}

FileScan scan_file(const std::string& path) {
    FileScan s;
    s.path = path;
    {
        Fd fd = open_for_reading(path);
        s.size = detail::file_size(fd.get(), path);
        unsigned char magic[4] = {};
        if (s.size >= 8) detail::pread_all(fd.get(), magic, 4, 0, path);
        const bool ii = magic[0] == 'I' && magic[1] == 'I' && (magic[2] == 42 || magic[2] == 43) && magic[3] == 0;
        const bool mm = magic[0] == 'M' && magic[1] == 'M' && magic[2] == 0 && (magic[3] == 42 || magic[3] == 43);
        if (!ii && !mm) throw InvalidInput(path + ": not a TIFF file (no TIFF header)");
    }

    TiffMessages messages;
    TiffHandle handle(path, messages);
    TIFF* tif = handle.get();
    if (!tif) {
        throw InvalidInput(path + ": corrupt TIFF: " + (messages.errors.empty() ? "libtiff cannot open it" : messages.errors));
    }
    s.swap = TIFFIsByteSwapped(tif) != 0;

    std::size_t ifd_index = 0;
    std::uint64_t last_dir_offset = 0;
    do {
        last_dir_offset = TIFFCurrentDirOffset(tif);
        const std::string where = path + ": page " + std::to_string(ifd_index + 1);
        std::uint32_t subfile = 0;
        if (TIFFGetField(tif, TIFFTAG_SUBFILETYPE, &subfile) && (subfile & FILETYPE_REDUCEDIMAGE)) {
            ++ifd_index;  // a thumbnail or pyramid level, not a slice
            continue;
        }
        if (TIFFIsTiled(tif)) {
            throw InvalidInput(where + " is tiled; TomoDEM reads strip TIFFs only (re-save it, e.g. with ImageJ)");
        }
        std::uint16_t compression = COMPRESSION_NONE, spp = 1, bps = 1, format = SAMPLEFORMAT_UINT;
        std::uint16_t photometric = PHOTOMETRIC_MINISBLACK;
        TIFFGetFieldDefaulted(tif, TIFFTAG_COMPRESSION, &compression);
        TIFFGetFieldDefaulted(tif, TIFFTAG_SAMPLESPERPIXEL, &spp);
        TIFFGetFieldDefaulted(tif, TIFFTAG_BITSPERSAMPLE, &bps);
        TIFFGetFieldDefaulted(tif, TIFFTAG_SAMPLEFORMAT, &format);
        const bool has_photometric = TIFFGetField(tif, TIFFTAG_PHOTOMETRIC, &photometric) != 0;
        if (compression != COMPRESSION_NONE) {
            throw InvalidInput(where + " is compressed (" + compression_name(compression) +
                               "); TomoDEM reads uncompressed TIFF only (re-save it uncompressed, e.g. with ImageJ)");
        }
        if (spp != 1 || (has_photometric && (photometric == PHOTOMETRIC_RGB || photometric == PHOTOMETRIC_YCBCR ||
                                             photometric == PHOTOMETRIC_SEPARATED))) {
            throw InvalidInput(where + " has " + std::to_string(spp) +
                               " samples per pixel (RGB or multi-channel); TomoDEM reads one-channel grayscale");
        }
        if (bps == 1) throw InvalidInput(where + " is 1-bit (bilevel); convert it to 8-bit");
        VoxelType type;
        if (bps == 8 && format == SAMPLEFORMAT_UINT)
            type = VoxelType::U8;
        else if (bps == 16 && format == SAMPLEFORMAT_UINT)
            type = VoxelType::U16;
        else if (bps == 32 && format == SAMPLEFORMAT_IEEEFP)
            type = VoxelType::F32;
        else
            throw InvalidInput(where + " holds " + sample_name(bps, format) +
                               " voxels; TomoDEM reads 8-bit, 16-bit unsigned and 32-bit float");

        std::uint32_t width = 0, height = 0;
        if (!TIFFGetField(tif, TIFFTAG_IMAGEWIDTH, &width) || !TIFFGetField(tif, TIFFTAG_IMAGELENGTH, &height) ||
            width == 0 || height == 0) {
            throw InvalidInput(where + " has no image width/height");
        }
        if (s.pages.empty()) {
            s.width = width;
            s.height = height;
            s.type = type;
            char* desc = nullptr;
            if (TIFFGetField(tif, TIFFTAG_IMAGEDESCRIPTION, &desc) && desc) s.description = desc;
            float xr = 0.f, yr = 0.f;
            if (TIFFGetField(tif, TIFFTAG_XRESOLUTION, &xr)) s.xres = xr;
            if (TIFFGetField(tif, TIFFTAG_YRESOLUTION, &yr)) s.yres = yr;
            TIFFGetFieldDefaulted(tif, TIFFTAG_RESOLUTIONUNIT, &s.resolution_unit);
        } else if (width != s.width || height != s.height) {
            throw InvalidInput(where + " is " + std::to_string(width) + "x" + std::to_string(height) + ", page 1 is " +
                               std::to_string(s.width) + "x" + std::to_string(s.height) +
                               "; every slice of a stack must have the same size");
        } else if (type != s.type) {
            throw InvalidInput(where + " is " + to_string(type) + ", page 1 is " + to_string(s.type) +
                               "; every slice of a stack must have the same type");
        }

        const std::size_t row_bytes = checked_mul(width, bps / 8, where + ": absurd image width");
        const std::size_t slice = checked_mul(row_bytes, height, where + ": absurd image size");
        // A header is cheap to forge; the file size is not. Nothing is allocated
        // for pixels before this check.
        if (slice > s.size) {
            throw IoError(path + ": truncated or corrupt: page " + std::to_string(ifd_index + 1) + " claims " +
                          std::to_string(width) + "x" + std::to_string(height) + " " + to_string(type) +
                          " voxels (" + human_bytes(slice) + ") but the file has " + human_bytes(s.size));
        }
        std::uint32_t rps = height;
        TIFFGetFieldDefaulted(tif, TIFFTAG_ROWSPERSTRIP, &rps);
        if (rps == 0 || rps > height) rps = height;
        const std::uint64_t nstrips_needed = (std::uint64_t(height) + rps - 1) / rps;
        const std::uint32_t nstrips = TIFFNumberOfStrips(tif);
        std::uint64_t* offsets = nullptr;
        std::uint64_t* counts = nullptr;
        if (!TIFFGetField(tif, TIFFTAG_STRIPOFFSETS, &offsets) || !offsets ||
            !TIFFGetField(tif, TIFFTAG_STRIPBYTECOUNTS, &counts) || !counts || nstrips < nstrips_needed) {
            throw InvalidInput(where + ": corrupt: missing or short strip offsets" +
                               (messages.errors.empty() ? std::string() : " (" + messages.errors + ")"));
        }
        Page page;
        page.offset = offsets[0];
        bool contiguous = true;
        const std::size_t strip_begin = s.strips.size();
        for (std::uint64_t k = 0; k < nstrips_needed; ++k) {
            const std::uint64_t rows = std::min<std::uint64_t>(rps, height - k * rps);
            const std::uint64_t need = rows * row_bytes;
            if (counts[k] < need) {
                throw InvalidInput(where + ": corrupt: strip " + std::to_string(k + 1) + " holds " +
                                   std::to_string(counts[k]) + " bytes, its " + std::to_string(rows) +
                                   " rows need " + std::to_string(need));
            }
            if (offsets[k] > s.size || need > s.size - offsets[k]) throw_truncated(s, ifd_index, offsets[k] + need);
            if (offsets[k] != offsets[0] + k * rps * row_bytes) contiguous = false;
            s.strips.push_back({offsets[k], need});
        }
        if (contiguous) {
            s.strips.resize(strip_begin);
        } else {
            page.strip_begin = static_cast<std::uint32_t>(strip_begin);
            page.strip_count = static_cast<std::uint32_t>(nstrips_needed);
        }
        s.pages.push_back(page);
        ++ifd_index;
        messages.errors.clear();
    } while (TIFFReadDirectory(tif));
    if (s.pages.empty()) throw InvalidInput(path + ": holds no full-resolution image");

    Fd fd = open_for_reading(path);
    const RawHeader raw(fd.get(), s.size, path);
    const std::size_t slice = std::size_t(s.width) * s.height * voxel_bytes(s.type);
    s.imagej = detail::parse_imagej_description(s.description);
    const auto& ij = s.imagej;
    if (!messages.errors.empty()) {
        // libtiff could not read the page header after page ifd_index.
        if (ij.from_imagej && ij.images > 1) {
            // ImageJ never reads past the first header of such a stack: neither
            // do we (a truncated one is caught by the size check below).
            const Page first = s.pages.front();
            s.pages.assign(1, first);
            s.strips.resize(first.strip_count ? first.strip_begin + first.strip_count : 0);
        } else {
            const auto next = raw.next_ifd(last_dir_offset);
            if (next && *next >= s.size) {
                throw IoError(path + ": truncated: the header of page " + std::to_string(ifd_index + 1) +
                              " would be at byte " + std::to_string(*next) + " but the file has " +
                              std::to_string(s.size) + " bytes");
            }
            throw InvalidInput(path + ": corrupt header of page " + std::to_string(ifd_index + 1) + ": " +
                               messages.errors);
        }
    }
    if (ij.from_imagej && ij.channels > 1) {
        throw InvalidInput(path + ": an ImageJ hyperstack with " + std::to_string(ij.channels) +
                           " channels; TomoDEM reads one-channel stacks (split the channels first)");
    }
    if (ij.from_imagej && ij.slices > 1 && ij.frames > 1) {
        throw InvalidInput(path + ": an ImageJ hyperstack with " + std::to_string(ij.slices) + " slices and " +
                           std::to_string(ij.frames) + " frames; TomoDEM reads one 3D stack (duplicate one frame)");
    }
    if (ij.from_imagej && ij.images > 1) {
        const Page first = s.pages.front();
        if (s.pages.size() > ij.images) {
            throw InvalidInput(path + ": corrupt: the ImageJ description says images=" + std::to_string(ij.images) +
                               " but the file has " + std::to_string(s.pages.size()) + " pages");
        }
        if (s.pages.size() < ij.images) {
            // ImageJ's large-stack layout: only the first page has a header.
            if (first.strip_count != 0) {
                throw InvalidInput(path + ": corrupt: images=" + std::to_string(ij.images) +
                                   " with a single header needs contiguous data, but page 1's strips are scattered");
            }
            const std::uint64_t end = first.offset + std::uint64_t(ij.images) * slice;
            if (ij.images > (s.size / slice) + 1 || end > s.size) {
                throw IoError(path + ": truncated: ImageJ stack of " + std::to_string(ij.images) +
                              " slices needs pixel data up to byte " + std::to_string(end) + " but the file has " +
                              std::to_string(s.size) + " bytes");
            }
            s.pages.assign(ij.images, first);
            for (std::size_t k = 0; k < ij.images; ++k) s.pages[k].offset = first.offset + k * slice;
            s.imagej_contiguous = true;
        } else {
            // Every page has its header. ImageJ still reads the slices as
            // contiguous: say whether they are (a libtiff-written "images=" file
            // is the trap of TOOLCHAIN.md; its IFDs give the right data here).
            bool contiguous = true;
            for (std::size_t k = 0; k < s.pages.size() && contiguous; ++k)
                contiguous = s.pages[k].strip_count == 0 && s.pages[k].offset == first.offset + k * slice;
            s.imagej_contiguous = contiguous;
        }
    }

    // Exact rationals for the calibration, when they agree with libtiff's floats.
    if (raw.ok() && (s.xres > 0.0 || s.yres > 0.0)) {
        const auto [x, y] = raw.resolution(raw.first_ifd());
        if (x > 0.0 && std::fabs(x - s.xres) <= 1e-6 * s.xres) s.xres = x;
        if (y > 0.0 && std::fabs(y - s.yres) <= 1e-6 * s.yres) s.yres = y;
    }
    return s;
}

bool is_tiff_name(const std::string& name) {
    if (name.empty() || name[0] == '.') return false;
    auto ends_with = [&](const char* ext) {
        const std::size_t n = std::strlen(ext);
        if (name.size() <= n) return false;
        for (std::size_t i = 0; i < n; ++i)
            if (std::tolower(static_cast<unsigned char>(name[name.size() - n + i])) != ext[i]) return false;
        return true;
    };
    return ends_with(".tif") || ends_with(".tiff");
}

// Natural order: "slice2" before "slice10"; runs of digits compare by value.
bool natural_less(const std::string& a, const std::string& b) {
    std::size_t i = 0, j = 0;
    while (i < a.size() && j < b.size()) {
        const bool da = std::isdigit(static_cast<unsigned char>(a[i])), db = std::isdigit(static_cast<unsigned char>(b[j]));
        if (da && db) {
            std::size_t ie = i, je = j;
            while (ie < a.size() && std::isdigit(static_cast<unsigned char>(a[ie]))) ++ie;
            while (je < b.size() && std::isdigit(static_cast<unsigned char>(b[je]))) ++je;
            std::size_t is = i, js = j;
            while (is + 1 < ie && a[is] == '0') ++is;
            while (js + 1 < je && b[js] == '0') ++js;
            if (ie - is != je - js) return ie - is < je - js;
            const int c = a.compare(is, ie - is, b, js, je - js);
            if (c != 0) return c < 0;
            i = ie;
            j = je;
        } else {
            if (a[i] != b[j]) return static_cast<unsigned char>(a[i]) < static_cast<unsigned char>(b[j]);
            ++i;
            ++j;
        }
    }
    if ((a.size() - i) != (b.size() - j)) return (a.size() - i) < (b.size() - j);
    return a < b;
}

std::vector<std::string> list_tiff_folder(const std::string& dir) {
    DIR* d = ::opendir(dir.c_str());
    if (!d) throw IoError(dir + ": cannot open folder: " + detail::errno_text());
    std::vector<std::string> names;
    while (const dirent* e = ::readdir(d)) {
        const std::string name = e->d_name;
        if (!is_tiff_name(name)) continue;
        struct stat st {};
        if (::stat((dir + "/" + name).c_str(), &st) == 0 && S_ISREG(st.st_mode)) names.push_back(name);
    }
    ::closedir(d);
    std::sort(names.begin(), names.end(), natural_less);
    if (names.empty()) throw InvalidInput(dir + ": folder holds no .tif/.tiff files");
    return names;
}

}  // namespace

struct TiffSlabReader::Impl {
    std::string path;
    TiffStackInfo info;
    std::vector<SourceFile> files;
    std::vector<Page> pages;
    std::vector<Strip> strips;
    std::size_t slice_bytes = 0;
    Fd fd;  // the single file's descriptor; folders open each file per read

    void read_pages(std::size_t k0, std::size_t count, char* out) const;
};

void TiffSlabReader::Impl::read_pages(std::size_t k0, std::size_t count, char* out) const {
    std::size_t k = k0;
    Fd folder_fd;
    std::uint32_t open_file = UINT32_MAX;
    while (k < k0 + count) {
        const Page& p = pages[k];
        int fd = this->fd.get();
        if (files.size() > 1) {
            if (p.file != open_file) {
                folder_fd = open_for_reading(files[p.file].path);
                open_file = p.file;
            }
            fd = folder_fd.get();
        }
        const std::string& name = files[p.file].path;
        char* dst = out + (k - k0) * slice_bytes;
        if (p.strip_count == 0) {
            // Merge the run of slices that lie back to back in the same file
            // (every ImageJ stack): one pread for the whole slab.
            std::size_t run = 1;
            while (k + run < k0 + count) {
                const Page& q = pages[k + run];
                if (q.file != p.file || q.strip_count != 0 || q.offset != p.offset + run * slice_bytes) break;
                ++run;
            }
            detail::pread_all(fd, dst, run * slice_bytes, p.offset, name);
            if (files[p.file].swap) detail::byte_swap(dst, run * slice_bytes / voxel_bytes(info.type), voxel_bytes(info.type));
            k += run;
        } else {
            char* at = dst;
            for (std::uint32_t s = 0; s < p.strip_count; ++s) {
                const Strip& st = strips[p.strip_begin + s];
                detail::pread_all(fd, at, st.bytes, st.offset, name);
                at += st.bytes;
            }
            if (files[p.file].swap) detail::byte_swap(dst, slice_bytes / voxel_bytes(info.type), voxel_bytes(info.type));
            ++k;
        }
    }
}

TiffSlabReader::TiffSlabReader(const std::string& path) : impl_(std::make_unique<Impl>()) {
    Impl& m = *impl_;
    m.path = path;
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0) throw IoError(path + ": cannot open: " + detail::errno_text());

    std::vector<FileScan> scans;
    if (S_ISDIR(st.st_mode)) {
        for (const auto& name : list_tiff_folder(path)) scans.push_back(scan_file(path + "/" + name));
    } else {
        scans.push_back(scan_file(path));
    }
    const FileScan& first = scans.front();
    for (std::size_t f = 0; f < scans.size(); ++f) {
        const FileScan& s = scans[f];
        if (s.width != first.width || s.height != first.height || s.type != first.type) {
            throw InvalidInput(s.path + " is " + std::to_string(s.width) + "x" + std::to_string(s.height) + " " +
                               to_string(s.type) + ", " + first.path + " is " + std::to_string(first.width) + "x" +
                               std::to_string(first.height) + " " + to_string(first.type) +
                               "; every slice of a stack must have the same size and type");
        }
        m.files.push_back({s.path, s.swap});
        const auto base = static_cast<std::uint32_t>(m.strips.size());
        m.strips.insert(m.strips.end(), s.strips.begin(), s.strips.end());
        for (Page p : s.pages) {
            p.file = static_cast<std::uint32_t>(f);
            if (p.strip_count) p.strip_begin += base;
            m.pages.push_back(p);
        }
    }

    TiffStackInfo& info = m.info;
    info.dims = {first.width, first.height, m.pages.size()};
    info.type = first.type;
    info.imagej_contiguous = scans.size() == 1 && first.imagej_contiguous;
    m.slice_bytes = info.dims.slice() * voxel_bytes(info.type);

    // Calibration (ImageJ's FileOpener): unit from the description, else from
    // ResolutionUnit; pixel size = 1 / resolution; z from "spacing=", which an
    // ImageJ stack omits when it is 1 unit.
    const auto& ij = first.imagej;
    std::string unit = ij.unit;
    if (unit.empty() && first.resolution_unit == RESUNIT_CENTIMETER) unit = "cm";
    if (unit.empty() && first.resolution_unit == RESUNIT_INCH) unit = "inch";
    info.unit = unit;
    double um = detail::micrometres_per_unit(unit);
    // 72 dpi is what non-scientific writers put in by default, not a pixel size.
    if (!ij.from_imagej && first.resolution_unit == RESUNIT_INCH && std::fabs(first.xres - 72.0) < 1e-9) um = 0.0;
    info.has_calibration = um > 0.0 && first.xres > 0.0;
    if (info.has_calibration) {
        info.spacing.x = um / first.xres;
        info.spacing.y = first.yres > 0.0 ? um / first.yres : info.spacing.x;
        if (ij.has_spacing) {
            info.spacing.z = ij.spacing * um;
            info.has_z_spacing = true;
        } else if (ij.from_imagej && ij.images > 1) {
            info.spacing.z = um;
            info.has_z_spacing = true;
        } else {
            info.spacing.z = info.spacing.x;
        }
    }
    if (scans.size() == 1) m.fd = open_for_reading(path);
}

TiffSlabReader::~TiffSlabReader() = default;

const TiffStackInfo& TiffSlabReader::info() const { return impl_->info; }

void TiffSlabReader::read_raw(std::size_t k0, std::size_t count, void* out) {
    const Impl& m = *impl_;
    if (k0 > m.info.dims.nz || count > m.info.dims.nz - k0) {
        throw InvalidInput(m.path + ": slices " + std::to_string(k0) + ".." + std::to_string(k0 + count) +
                           " are outside the stack's " + std::to_string(m.info.dims.nz) + " slices");
    }
    m.read_pages(k0, count, static_cast<char*>(out));
}

template <class T>
void TiffSlabReader::read_slab(std::size_t k0, std::size_t count, Volume<T>& into) {
    const Impl& m = *impl_;
    if (k0 > m.info.dims.nz || count > m.info.dims.nz - k0) {
        throw InvalidInput(m.path + ": slices " + std::to_string(k0) + ".." + std::to_string(k0 + count) +
                           " are outside the stack's " + std::to_string(m.info.dims.nz) + " slices");
    }
    const Dims dims{m.info.dims.nx, m.info.dims.ny, count};
    if (into.dims() != dims) into = Volume<T>(dims, m.info.spacing);
    into.set_spacing(m.info.spacing);
    if (m.info.type == voxel_type_of<T>()) {
        m.read_pages(k0, count, reinterpret_cast<char*>(into.data()));
    } else {
        std::vector<char> buf(m.slice_bytes);
        for (std::size_t k = 0; k < count; ++k) {
            m.read_pages(k0 + k, 1, buf.data());
            detail::convert_voxels(buf.data(), m.info.type, m.info.dims.slice(), into.slice(k));
        }
    }
}

template <class T>
Volume<T> TiffSlabReader::read_slab(std::size_t k0, std::size_t count) {
    Volume<T> v;
    read_slab(k0, count, v);
    return v;
}

template Volume<std::uint8_t> TiffSlabReader::read_slab<std::uint8_t>(std::size_t, std::size_t);
template Volume<std::uint16_t> TiffSlabReader::read_slab<std::uint16_t>(std::size_t, std::size_t);
template Volume<float> TiffSlabReader::read_slab<float>(std::size_t, std::size_t);
template void TiffSlabReader::read_slab<std::uint8_t>(std::size_t, std::size_t, Volume<std::uint8_t>&);
template void TiffSlabReader::read_slab<std::uint16_t>(std::size_t, std::size_t, Volume<std::uint16_t>&);
template void TiffSlabReader::read_slab<float>(std::size_t, std::size_t, Volume<float>&);

TiffStackInfo read_tiff_info(const std::string& path) { return TiffSlabReader(path).info(); }

}  // namespace tomodem
