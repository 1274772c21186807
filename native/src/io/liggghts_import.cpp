// LIGGGHTS / LAMMPS custom dumps back into the bead list of the contract
// (liggghts.hpp). The file is read line by line, keeping one frame, so a dump
// of millions of beads over many snapshots needs memory for one frame only.
//
// A frame is:
//     ITEM: TIMESTEP / N / ITEM: NUMBER OF ATOMS / n / ITEM: BOX BOUNDS ... /
//     3 lines / ITEM: ATOMS col col ... / n lines
#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <unordered_map>

#include "tomodem/error.hpp"
#include "tomodem/liggghts.hpp"

namespace tomodem {

namespace {

std::vector<std::string> words(const std::string& line) {
    std::vector<std::string> w;
    std::istringstream s(line);
    std::string t;
    while (s >> t) w.push_back(t);
    return w;
}

struct Reader {
    std::istream& in;
    const std::string& name;
    std::size_t line_no = 0;
    std::string line;

    bool next() {
        if (!std::getline(in, line)) return false;
        ++line_no;
        if (!line.empty() && line.back() == '\r') line.pop_back();
        return true;
    }
    std::string at() const { return name + " line " + std::to_string(line_no); }
    [[noreturn]] void fail(const std::string& what) const { throw InvalidInput(at() + ": " + what); }
    void expect_more(const std::string& what) {
        if (!next())
            throw InvalidInput(name + ": ends after line " + std::to_string(line_no) + " while reading " + what);
    }
    long long integer(const std::string& text, const std::string& what) const {
        long long v = 0;
        const auto* b = text.data();
        const auto* e = text.data() + text.size();
        const auto r = std::from_chars(b, e, v);
        if (r.ec != std::errc() || r.ptr != e) fail(what + " '" + text + "' is not an integer");
        return v;
    }
    double number(const std::string& text, const std::string& what) const {
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        if (text.empty() || end != text.c_str() + text.size()) fail(what + " '" + text + "' is not a number");
        if (!std::isfinite(v)) fail(what + " '" + text + "' is not finite");
        return v;
    }
};

}  // namespace

LiggghtsDumpFrame parse_liggghts_dump(std::istream& in, const std::string& name, std::optional<std::int64_t> timestep,
                                      double length_unit_m) {
    if (!(length_unit_m > 0.0)) throw InvalidInput("dump length unit must be positive");
    const double to_um = length_unit_m * 1e6;
    Reader r{in, name, 0, {}};
    LiggghtsDumpFrame best;
    bool have = false;
    std::vector<std::int64_t> seen;
    int frames = 0;

    while (r.next()) {
        if (r.line.find_first_not_of(" \t") == std::string::npos) continue;
        if (r.line.rfind("ITEM: TIMESTEP", 0) != 0)
            r.fail("expected 'ITEM: TIMESTEP', found '" + r.line.substr(0, 40) + "'");
        r.expect_more("the timestep");
        const auto ts_words = words(r.line);
        if (ts_words.size() != 1) r.fail("expected one timestep number");
        const std::int64_t ts = r.integer(ts_words[0], "timestep");
        r.expect_more("ITEM: NUMBER OF ATOMS");
        if (r.line.rfind("ITEM: NUMBER OF ATOMS", 0) != 0) r.fail("expected 'ITEM: NUMBER OF ATOMS'");
        r.expect_more("the number of atoms");
        const auto n_words = words(r.line);
        if (n_words.size() != 1) r.fail("expected one atom count");
        const long long n = r.integer(n_words[0], "number of atoms");
        if (n < 0) r.fail("negative number of atoms");
        r.expect_more("ITEM: BOX BOUNDS");
        if (r.line.rfind("ITEM: BOX BOUNDS", 0) != 0) r.fail("expected 'ITEM: BOX BOUNDS'");
        for (int k = 0; k < 3; ++k) r.expect_more("the box bounds");
        r.expect_more("ITEM: ATOMS");
        if (r.line.rfind("ITEM: ATOMS", 0) != 0) r.fail("expected 'ITEM: ATOMS' with the column names");
        const auto cols = words(r.line.substr(11));
        std::unordered_map<std::string, std::size_t> col;
        for (std::size_t i = 0; i < cols.size(); ++i) col[cols[i]] = i;
        const auto need = [&](const std::string& c) {
            const auto it = col.find(c);
            if (it == col.end()) {
                if ((c == "x" || c == "y" || c == "z") && (col.count("xs") || col.count("xu"))) {
                    r.fail("scaled or unwrapped coordinates (xs/xu) are not supported: dump x y z");
                }
                r.fail("dump has no column '" + c + "' (needs id x y z radius)");
            }
            return it->second;
        };
        const std::size_t c_id = need("id"), c_x = need("x"), c_y = need("y"), c_z = need("z");
        const bool has_radius = col.count("radius") > 0;
        if (!has_radius && !col.count("diameter")) r.fail("dump has no column 'radius' or 'diameter'");
        const std::size_t c_r = has_radius ? col["radius"] : col["diameter"];
        const double r_factor = has_radius ? 1.0 : 0.5;
        const bool has_v = col.count("vx") && col.count("vy") && col.count("vz");
        const bool has_w = col.count("omegax") && col.count("omegay") && col.count("omegaz");
        ++frames;
        seen.push_back(ts);
        const bool keep = !timestep || *timestep == ts;
        BeadList beads;
        // A header may claim any count: reserve no more than the lines that can follow.
        if (keep) beads.reserve(static_cast<std::size_t>(std::min<long long>(static_cast<long long>(n), 1 << 16)));
        std::set<std::int64_t> ids;
        for (long long a = 0; a < n; ++a) {
            r.expect_more("atom " + std::to_string(a + 1) + " of " + std::to_string(n) + " of timestep " +
                          std::to_string(ts));
            if (!keep) continue;
            const auto w = words(r.line);
            if (w.size() != cols.size()) {
                r.fail("expected " + std::to_string(cols.size()) + " values, found " + std::to_string(w.size()));
            }
            Bead b;
            b.id = r.integer(w[c_id], "id");
            if (b.id <= 0) r.fail("id " + w[c_id] + " is not positive");
            if (!ids.insert(b.id).second) r.fail("duplicate id " + w[c_id]);
            b.centre_um = {r.number(w[c_x], "x") * to_um, r.number(w[c_y], "y") * to_um, r.number(w[c_z], "z") * to_um};
            b.radius_um = r.number(w[c_r], has_radius ? "radius" : "diameter") * r_factor * to_um;
            if (!(b.radius_um > 0.0)) r.fail("radius " + w[c_r] + " is not positive");
            if (has_v) {
                b.velocity_um_s = {r.number(w[col["vx"]], "vx") * to_um, r.number(w[col["vy"]], "vy") * to_um,
                                   r.number(w[col["vz"]], "vz") * to_um};
            }
            if (has_w) {
                b.angular_velocity_rad_s = {r.number(w[col["omegax"]], "omegax"), r.number(w[col["omegay"]], "omegay"),
                                            r.number(w[col["omegaz"]], "omegaz")};
            }
            beads.push_back(std::move(b));
        }
        if (keep) {
            std::sort(beads.begin(), beads.end(), [](const Bead& a, const Bead& b) { return a.id < b.id; });
            best.timestep = ts;
            best.beads = std::move(beads);
            have = true;
        }
    }
    if (frames == 0) throw InvalidInput(name + ": no dump frame (expected 'ITEM: TIMESTEP')");
    if (!have) {
        std::string list;
        for (std::size_t i = 0; i < seen.size() && i < 20; ++i) list += (i ? ", " : "") + std::to_string(seen[i]);
        if (seen.size() > 20) list += ", ... " + std::to_string(seen.back());
        throw InvalidInput(name + ": no frame at timestep " + std::to_string(*timestep) +
                           " (timesteps present: " + list + ")");
    }
    best.frames_in_file = frames;
    return best;
}

LiggghtsDumpFrame read_liggghts_dump(const std::string& path, std::optional<std::int64_t> timestep,
                                     double length_unit_m) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw IoError("cannot read " + path);
    return parse_liggghts_dump(in, path, timestep, length_unit_m);
}

int carry_bead_provenance(BeadList& beads, const BeadList& reference) {
    std::unordered_map<std::int64_t, const Bead*> by_id;
    for (const Bead& b : reference) by_id[b.id] = &b;
    int missing = 0;
    for (Bead& b : beads) {
        const auto it = by_id.find(b.id);
        if (it == by_id.end()) {
            ++missing;
            continue;
        }
        b.status = it->second->status;
        b.flag_reason = it->second->flag_reason;
        b.quality = it->second->quality;
        b.shape = it->second->shape;
    }
    return missing;
}

}  // namespace tomodem
