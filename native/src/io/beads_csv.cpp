// The bead list CSV of CONTRACT.md: id,x_um,y_um,z_um,r_um,status plus the
// optional columns every reader understands. Unknown columns are ignored;
// every problem is reported with the file name and line number.
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <map>
#include <set>
#include <sstream>
#include <unordered_set>

#include "tomodem/error.hpp"
#include "tomodem/io.hpp"

namespace tomodem {

std::string to_string(BeadStatus s) {
    switch (s) {
        case BeadStatus::Auto: return "auto";
        case BeadStatus::Merged: return "merged";
        case BeadStatus::Split: return "split";
        case BeadStatus::Manual: return "manual";
        case BeadStatus::Flagged: return "flagged";
    }
    return "auto";
}

BeadStatus parse_bead_status(const std::string& s) {
    if (s.empty() || s == "auto") return BeadStatus::Auto;
    if (s == "merged") return BeadStatus::Merged;
    if (s == "split") return BeadStatus::Split;
    if (s == "manual") return BeadStatus::Manual;
    if (s == "flagged") return BeadStatus::Flagged;
    throw InvalidInput("unknown bead status '" + s + "' (auto, merged, split, manual or flagged)");
}

namespace {

std::vector<std::string> split_csv_line(const std::string& line) {
    std::vector<std::string> out;
    std::string cur;
    bool quoted = false;
    for (std::size_t i = 0; i < line.size(); ++i) {
        const char c = line[i];
        if (quoted) {
            if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
                cur += '"';
                ++i;
            } else if (c == '"') {
                quoted = false;
            } else {
                cur += c;
            }
        } else if (c == '"') {
            quoted = true;
        } else if (c == ',') {
            out.push_back(cur);
            cur.clear();
        } else {
            cur += c;
        }
    }
    out.push_back(cur);
    for (auto& f : out) {  // trim spaces a spreadsheet may add
        const auto b = f.find_first_not_of(" \t");
        const auto e = f.find_last_not_of(" \t");
        f = b == std::string::npos ? std::string() : f.substr(b, e - b + 1);
    }
    return out;
}

std::string where(const std::string& name, std::size_t line) { return name + " line " + std::to_string(line); }

double parse_double(const std::string& s, const std::string& column, const std::string& at) {
    if (s.empty()) throw InvalidInput(at + ": column " + column + " is empty");
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    if (end != s.c_str() + s.size()) throw InvalidInput(at + ": column " + column + " = '" + s + "' is not a number");
    if (!std::isfinite(v)) throw InvalidInput(at + ": column " + column + " = '" + s + "' is not finite");
    return v;
}

std::int64_t parse_id(const std::string& s, const std::string& at) {
    std::int64_t v = 0;
    auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (s.empty() || ec != std::errc() || p != s.data() + s.size()) {
        // Spreadsheets write "12.0": accept an integral float.
        char* end = nullptr;
        const double d = std::strtod(s.c_str(), &end);
        if (s.empty() || end != s.c_str() + s.size() || !std::isfinite(d) || d != std::floor(d) || std::fabs(d) > 9e15) {
            throw InvalidInput(at + ": id '" + s + "' is not an integer");
        }
        v = static_cast<std::int64_t>(d);
    }
    if (v <= 0) throw InvalidInput(at + ": id " + s + " must be positive");
    return v;
}

std::string format_number(double v) {
    // Shortest representation that reads back to the same double.
    char buf[64];
    auto [p, ec] = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, p);
}

}  // namespace

BeadList parse_beads_csv(const std::string& text, const std::string& name) {
    std::istringstream in(text);
    std::string line;
    std::size_t line_no = 0;
    std::map<std::string, std::size_t> col;
    // Header: the first line that is not empty.
    while (std::getline(in, line)) {
        ++line_no;
        if (!line.empty() && line.back() == '\r') line.pop_back();
        if (line_no == 1 && line.rfind("\xEF\xBB\xBF", 0) == 0) line = line.substr(3);  // UTF-8 BOM
        if (line.find_first_not_of(" \t") == std::string::npos) continue;
        const auto fields = split_csv_line(line);
        for (std::size_t i = 0; i < fields.size(); ++i) {
            if (!col.emplace(fields[i], i).second) {
                throw InvalidInput(where(name, line_no) + ": column '" + fields[i] + "' appears twice in the header");
            }
        }
        break;
    }
    if (col.empty()) throw InvalidInput(name + ": empty file, expected a header id,x_um,y_um,z_um,r_um,status");
    for (const char* req : {"id", "x_um", "y_um", "z_um", "r_um"}) {
        if (!col.count(req)) {
            throw InvalidInput(where(name, line_no) + ": missing required column " + req +
                               " (header must have id,x_um,y_um,z_um,r_um)");
        }
    }
    auto index_of = [&](const char* c) -> long { auto it = col.find(c); return it == col.end() ? -1 : static_cast<long>(it->second); };
    const long c_id = index_of("id"), c_x = index_of("x_um"), c_y = index_of("y_um"), c_z = index_of("z_um"),
               c_r = index_of("r_um"), c_status = index_of("status"), c_reason = index_of("flag_reason"),
               c_quality = index_of("quality"), c_fixed = index_of("fixed"), c_shape = index_of("shape");
    const long c_v[3] = {index_of("vx_um_s"), index_of("vy_um_s"), index_of("vz_um_s")};
    const long c_w[3] = {index_of("wx_rad_s"), index_of("wy_rad_s"), index_of("wz_rad_s")};
    const std::size_t n_cols = col.size();

    BeadList beads;
    std::unordered_set<std::int64_t> ids;
    while (std::getline(in, line)) {
        ++line_no;
        if (!line.empty() && line.back() == '\r') line.pop_back();
        if (line.find_first_not_of(" \t") == std::string::npos) continue;
        const auto f = split_csv_line(line);
        const std::string at = where(name, line_no);
        if (f.size() < n_cols) {
            throw InvalidInput(at + ": " + std::to_string(f.size()) + " fields, the header has " + std::to_string(n_cols));
        }
        auto field = [&](long c) -> const std::string& { return f[static_cast<std::size_t>(c)]; };
        Bead b;
        b.id = parse_id(field(c_id), at);
        if (!ids.insert(b.id).second) throw InvalidInput(at + ": duplicate id " + std::to_string(b.id));
        b.centre_um = {parse_double(field(c_x), "x_um", at), parse_double(field(c_y), "y_um", at),
                       parse_double(field(c_z), "z_um", at)};
        b.radius_um = parse_double(field(c_r), "r_um", at);
        if (b.radius_um <= 0) throw InvalidInput(at + ": r_um = " + field(c_r) + " must be positive (bead id " + std::to_string(b.id) + ")");
        if (c_status >= 0) {
            try {
                b.status = parse_bead_status(field(c_status));
            } catch (const InvalidInput& e) {
                throw InvalidInput(at + ": " + e.what());
            }
        }
        if (c_reason >= 0) b.flag_reason = field(c_reason);
        if (c_quality >= 0 && !field(c_quality).empty()) b.quality = parse_double(field(c_quality), "quality", at);
        if (c_fixed >= 0 && !field(c_fixed).empty()) b.fixed = parse_double(field(c_fixed), "fixed", at) != 0.0;
        if (c_shape >= 0) b.shape = field(c_shape);
        for (int a = 0; a < 3; ++a) {
            static const char* vn[3] = {"vx_um_s", "vy_um_s", "vz_um_s"};
            static const char* wn[3] = {"wx_rad_s", "wy_rad_s", "wz_rad_s"};
            if (c_v[a] >= 0 && !field(c_v[a]).empty()) b.velocity_um_s[a] = parse_double(field(c_v[a]), vn[a], at);
            if (c_w[a] >= 0 && !field(c_w[a]).empty()) b.angular_velocity_rad_s[a] = parse_double(field(c_w[a]), wn[a], at);
        }
        beads.push_back(std::move(b));
    }
    return beads;
}

BeadList read_beads_csv(const std::string& path) { return parse_beads_csv(read_text_file(path), path); }

std::string format_beads_csv(const BeadList& beads, const BeadCsvColumns& columns) {
    bool any_reason = false, any_quality = false, any_motion = columns.motion, any_fixed = columns.fixed, any_shape = false;
    for (const auto& b : beads) {
        any_reason |= !b.flag_reason.empty();
        any_quality |= b.quality >= 0;
        any_fixed |= b.fixed;
        any_shape |= !b.shape.empty();
        for (int a = 0; a < 3; ++a) any_motion |= b.velocity_um_s[a] != 0 || b.angular_velocity_rad_s[a] != 0;
    }
    std::ostringstream o;
    o << "id,x_um,y_um,z_um,r_um,status";
    if (any_reason) o << ",flag_reason";
    if (any_quality) o << ",quality";
    if (any_motion) o << ",vx_um_s,vy_um_s,vz_um_s,wx_rad_s,wy_rad_s,wz_rad_s";
    if (any_fixed) o << ",fixed";
    if (any_shape) o << ",shape";
    o << '\n';
    for (const auto& b : beads) {
        o << b.id << ',' << format_number(b.centre_um[0]) << ',' << format_number(b.centre_um[1]) << ','
          << format_number(b.centre_um[2]) << ',' << format_number(b.radius_um) << ',' << to_string(b.status);
        if (any_reason) o << ',' << b.flag_reason;
        if (any_quality) o << ',' << (b.quality >= 0 ? format_number(b.quality) : std::string());
        if (any_motion) {
            for (int a = 0; a < 3; ++a) o << ',' << format_number(b.velocity_um_s[a]);
            for (int a = 0; a < 3; ++a) o << ',' << format_number(b.angular_velocity_rad_s[a]);
        }
        if (any_fixed) o << ',' << (b.fixed ? 1 : 0);
        if (any_shape) o << ',' << b.shape;
        o << '\n';
    }
    return o.str();
}

void write_beads_csv(const std::string& path, const BeadList& beads, const BeadCsvColumns& columns) {
    write_file_atomic(path, format_beads_csv(beads, columns));
}

}  // namespace tomodem
