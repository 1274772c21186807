#include "volume/tiff_format.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>
#include <sstream>

namespace tomodem::detail {

namespace {

std::atomic<std::uint64_t> g_multi_ifd_limit{0xFFFFFFFFull};

std::string trim(const std::string& s) {
    const auto b = s.find_first_not_of(" \t\r");
    if (b == std::string::npos) return {};
    const auto e = s.find_last_not_of(" \t\r");
    return s.substr(b, e - b + 1);
}

void append_utf8(std::string& out, unsigned cp) {
    if (cp < 0x80) {
        out += char(cp);
    } else if (cp < 0x800) {
        out += char(0xC0 | (cp >> 6));
        out += char(0x80 | (cp & 0x3F));
    } else {
        out += char(0xE0 | (cp >> 12));
        out += char(0x80 | ((cp >> 6) & 0x3F));
        out += char(0x80 | (cp & 0x3F));
    }
}

// ImageJ escapes non-ASCII characters of a description line as "\uXXXX".
std::string unescape(const std::string& s) {
    std::string out;
    for (std::size_t i = 0; i < s.size(); ++i) {
        if (s[i] == '\\' && i + 6 <= s.size() && s[i + 1] == 'u') {
            unsigned cp = 0;
            const auto r = std::from_chars(s.data() + i + 2, s.data() + i + 6, cp, 16);
            if (r.ec == std::errc() && r.ptr == s.data() + i + 6) {
                append_utf8(out, cp);
                i += 5;
                continue;
            }
        }
        out += s[i];
    }
    return out;
}

double parse_number(const std::string& s, bool& ok) {
    double v = 0.0;
    const std::string t = trim(s);
    const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
    ok = r.ec == std::errc() && r.ptr == t.data() + t.size() && std::isfinite(v);
    return v;
}

std::size_t parse_count(const std::string& s) {
    bool ok = false;
    const double v = parse_number(s, ok);
    if (!ok || v < 1.0 || v > 1e15) return 0;
    return static_cast<std::size_t>(v);
}

std::string shortest(double v) {
    char buf[64];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, r.ptr);
}

}  // namespace

std::uint64_t multi_ifd_limit_bytes() { return g_multi_ifd_limit.load(); }

ScopedMultiIfdLimit::ScopedMultiIfdLimit(std::uint64_t bytes) : saved_(g_multi_ifd_limit.exchange(bytes)) {}
ScopedMultiIfdLimit::~ScopedMultiIfdLimit() { g_multi_ifd_limit.store(saved_); }

ImageJDescription parse_imagej_description(const std::string& text) {
    ImageJDescription d;
    d.from_imagej = text.rfind("ImageJ", 0) == 0;
    std::istringstream in(text);
    std::string line;
    while (std::getline(in, line)) {
        const auto eq = line.find('=');
        if (eq == std::string::npos) continue;
        const std::string key = trim(line.substr(0, eq));
        const std::string value = line.substr(eq + 1);
        if (key == "images") {
            d.images = parse_count(value);
        } else if (key == "channels") {
            d.channels = std::max<std::size_t>(1, parse_count(value));
        } else if (key == "slices") {
            d.slices = std::max<std::size_t>(1, parse_count(value));
        } else if (key == "frames") {
            d.frames = std::max<std::size_t>(1, parse_count(value));
        } else if (key == "unit") {
            d.unit = trim(unescape(value));
        } else if (key == "spacing") {
            bool ok = false;
            const double v = parse_number(value, ok);
            // ImageJ stores |spacing| (a negative one only flips the stack).
            if (ok && v != 0.0) {
                d.has_spacing = true;
                d.spacing = std::fabs(v);
            }
        }
    }
    return d;
}

std::string imagej_description(std::size_t nz, double spacing_z_um) {
    std::string s = "ImageJ=1.53t\n";
    if (nz > 1) s += "images=" + std::to_string(nz) + "\nslices=" + std::to_string(nz) + "\n";
    s += "unit=micron\n";
    s += "spacing=" + shortest(spacing_z_um) + "\n";
    if (nz > 1) s += "loop=false\n";
    return s;
}

double micrometres_per_unit(const std::string& unit_in) {
    const std::string t = trim(unit_in);
    // Lower case; micro sign (UTF-8 U+00B5), Greek mu (U+03BC), Latin-1 micro -> 'u'.
    std::string u;
    for (std::size_t i = 0; i < t.size();) {
        if (t.compare(i, 2, "\xC2\xB5") == 0 || t.compare(i, 2, "\xCE\xBC") == 0) {
            u += 'u';
            i += 2;
        } else if (static_cast<unsigned char>(t[i]) == 0xB5) {
            u += 'u';
            ++i;
        } else {
            u += char(std::tolower(static_cast<unsigned char>(t[i])));
            ++i;
        }
    }
    if (u == "micron" || u == "microns" || u == "um" || u == "micrometer" || u == "micrometre" ||
        u == "micrometers" || u == "micrometres")
        return 1.0;
    if (u == "mm" || u == "millimeter" || u == "millimetre" || u == "millimeters" || u == "millimetres")
        return 1000.0;
    if (u == "nm" || u == "nanometer" || u == "nanometre" || u == "nanometers" || u == "nanometres")
        return 1e-3;
    if (u == "cm" || u == "centimeter" || u == "centimetre") return 1e4;
    if (u == "m" || u == "meter" || u == "metre" || u == "meters" || u == "metres") return 1e6;
    if (u == "inch" || u == "inches" || u == "in") return 25400.0;
    return 0.0;
}

std::pair<std::uint32_t, std::uint32_t> to_rational(double value) {
    constexpr double kMax = 4294967295.0;
    if (!(value > 0.0) || !std::isfinite(value)) return {0, 1};
    // Spacings are usually short decimals (4, 0.7, 2.5 um): then 1/spacing =
    // 10^k / (spacing * 10^k) exactly, and den/num gives back the same double.
    const double spacing = 1.0 / value;
    for (int k = 0; k <= 9; ++k) {
        const double scale = std::pow(10.0, k);
        const double a = std::round(spacing * scale);
        if (a < 1.0 || a > kMax) continue;
        if (std::fabs(a - spacing * scale) > 1e-9 * a) continue;
        std::uint64_t num = static_cast<std::uint64_t>(scale), den = static_cast<std::uint64_t>(a);
        const std::uint64_t g = std::gcd(num, den);
        num /= g;
        den /= g;
        if (num <= 0xFFFFFFFFull && den <= 0xFFFFFFFFull &&
            static_cast<double>(den) / static_cast<double>(num) == spacing)
            return {static_cast<std::uint32_t>(num), static_cast<std::uint32_t>(den)};
    }
    // Otherwise the best approximation with both terms below 2^32 (continued fraction).
    std::uint64_t p0 = 0, q0 = 1, p1 = 1, q1 = 0;
    double x = value;
    for (int it = 0; it < 64; ++it) {
        const double a = std::floor(x);
        if (a > kMax) break;
        const std::uint64_t ai = static_cast<std::uint64_t>(a);
        const std::uint64_t p2 = ai * p1 + p0, q2 = ai * q1 + q0;
        if (p2 > 0xFFFFFFFFull || q2 > 0xFFFFFFFFull) break;
        p0 = p1;
        q0 = q1;
        p1 = p2;
        q1 = q2;
        const double frac = x - a;
        if (frac < 1e-15) break;
        x = 1.0 / frac;
    }
    if (q1 == 0 || p1 == 0) {
        // value beyond the range of a 32-bit rational: clamp.
        return value >= 1.0 ? std::pair<std::uint32_t, std::uint32_t>{0xFFFFFFFFu, 1u}
                            : std::pair<std::uint32_t, std::uint32_t>{1u, 0xFFFFFFFFu};
    }
    return {static_cast<std::uint32_t>(p1), static_cast<std::uint32_t>(q1)};
}

std::string errno_text() { return std::strerror(errno); }

void pread_all(int fd, void* buf, std::size_t n, std::uint64_t offset, const std::string& path) {
    auto* p = static_cast<char*>(buf);
    while (n > 0) {
        const std::size_t chunk = std::min<std::size_t>(n, std::size_t{1} << 30);
        const ssize_t got = ::pread(fd, p, chunk, static_cast<off_t>(offset));
        if (got < 0) {
            if (errno == EINTR) continue;
            throw IoError(path + ": read failed at byte " + std::to_string(offset) + ": " + errno_text());
        }
        if (got == 0) {
            throw IoError(path + ": truncated: pixel data ends at byte " + std::to_string(offset) +
                          ", before the end of the image");
        }
        p += got;
        n -= static_cast<std::size_t>(got);
        offset += static_cast<std::uint64_t>(got);
    }
}

void write_all(int fd, const void* buf, std::size_t n, const std::string& path) {
    const auto* p = static_cast<const char*>(buf);
    while (n > 0) {
        const std::size_t chunk = std::min<std::size_t>(n, std::size_t{1} << 30);
        const ssize_t put = ::write(fd, p, chunk);
        if (put < 0) {
            if (errno == EINTR) continue;
            throw IoError(path + ": write failed: " + errno_text());
        }
        p += put;
        n -= static_cast<std::size_t>(put);
    }
}

std::uint64_t file_size(int fd, const std::string& path) {
    struct stat st {};
    if (::fstat(fd, &st) != 0) throw IoError(path + ": cannot stat: " + errno_text());
    return static_cast<std::uint64_t>(st.st_size);
}

std::size_t checked_mul(std::size_t a, std::size_t b, const std::string& what) {
    std::size_t r = 0;
    if (__builtin_mul_overflow(a, b, &r)) throw InvalidInput(what);
    return r;
}

void byte_swap(void* data, std::size_t n, std::size_t bytes) {
    if (bytes == 2) {
        auto* p = static_cast<std::uint16_t*>(data);
        for (std::size_t i = 0; i < n; ++i) p[i] = __builtin_bswap16(p[i]);
    } else if (bytes == 4) {
        auto* p = static_cast<std::uint32_t*>(data);
        for (std::size_t i = 0; i < n; ++i) p[i] = __builtin_bswap32(p[i]);
    }
}

namespace {

template <class T, class S>
T convert_one(S s) {
    if constexpr (std::is_same_v<T, S>) {
        return s;
    } else if constexpr (std::is_floating_point_v<T>) {
        return static_cast<T>(s);
    } else if constexpr (std::is_floating_point_v<S>) {
        if (std::isnan(s)) return T{0};
        const double r = std::nearbyint(static_cast<double>(s));
        if (r <= 0.0) return T{0};
        if (r >= static_cast<double>(std::numeric_limits<T>::max())) return std::numeric_limits<T>::max();
        return static_cast<T>(r);
    } else {
        return s > std::numeric_limits<T>::max() ? std::numeric_limits<T>::max() : static_cast<T>(s);
    }
}

template <class T, class S>
void convert_all(const void* src, std::size_t n, T* dst) {
    const auto* s = static_cast<const S*>(src);
    for (std::size_t i = 0; i < n; ++i) dst[i] = convert_one<T>(s[i]);
}

}  // namespace

template <class T>
void convert_voxels(const void* src, VoxelType from, std::size_t n, T* dst) {
    switch (from) {
        case VoxelType::U8: convert_all<T, std::uint8_t>(src, n, dst); break;
        case VoxelType::U16: convert_all<T, std::uint16_t>(src, n, dst); break;
        case VoxelType::F32: convert_all<T, float>(src, n, dst); break;
    }
}

template void convert_voxels<std::uint8_t>(const void*, VoxelType, std::size_t, std::uint8_t*);
template void convert_voxels<std::uint16_t>(const void*, VoxelType, std::size_t, std::uint16_t*);
template void convert_voxels<float>(const void*, VoxelType, std::size_t, float*);

}  // namespace tomodem::detail
