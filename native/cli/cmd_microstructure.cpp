// tomodem microstructure BEADS.csv CONTAINER.json --out DIR
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "command.hpp"
#include "tomodem/io.hpp"
#include "tomodem/microstructure.hpp"
#include "tomodem/plot.hpp"

namespace tomodem::cli {
namespace {

void write_profile(const std::string& path, const char* column, const Profile& p) {
    std::ostringstream o;
    o << column << ",packing_fraction\n";
    for (std::size_t i = 0; i < p.position_um.size(); ++i) o << p.position_um[i] << ',' << p.packing_fraction[i] << '\n';
    write_file_atomic(path, o.str());
}

int run(Args& a) {
    const std::string beads_path = a.positional(0, "BEADS.csv");
    const std::string container_path = a.positional(1, "CONTAINER.json");
    const std::string out = a.required("out");
    MicrostructureOptions o;
    o.contact_gap_um = a.number("gap-um", -1);
    o.axial_bin_um = a.number("axial-bin-um", -1);
    o.wall_bin_um = a.number("wall-bin-um", -1);
    o.radius_bins = static_cast<int>(a.integer("radius-bins", 0));
    o.nominal_mean_um = a.number("nominal-mean-um", 0);
    o.nominal_sd_um = a.number("nominal-sd-um", 0);
    a.finish(2);

    const BeadList beads = read_beads_csv(beads_path);
    const Container c = read_container_json(container_path);
    const Microstructure m = analyse_microstructure(beads, c, o);
    std::filesystem::create_directories(out);
    const auto at = [&](const char* f) { return (std::filesystem::path(out) / f).string(); };

    {
        std::ostringstream s;
        s << "r_um,count" << (m.radius_nominal_counts.empty() ? "" : ",nominal_count") << '\n';
        for (std::size_t i = 0; i < m.radius_counts.size(); ++i) {
            s << m.radius_bin_centres_um[i] << ',' << m.radius_counts[i];
            if (!m.radius_nominal_counts.empty()) s << ',' << m.radius_nominal_counts[i];
            s << '\n';
        }
        write_file_atomic(at("radius_histogram.csv"), s.str());
        Plot p("Radius distribution", "r (um)", "beads");
        const double w = m.radius_bin_centres_um.size() > 1 ? m.radius_bin_centres_um[1] - m.radius_bin_centres_um[0] : 1.0;
        p.bars(m.radius_bin_centres_um, m.radius_counts, 0.9 * w, "measured");
        if (!m.radius_nominal_counts.empty()) p.line(m.radius_bin_centres_um, m.radius_nominal_counts, "nominal");
        p.write_png(at("radius_histogram.png"));
    }
    write_profile(at("profile_axial.csv"), "height_um", m.axial);
    {
        Plot p("Packing fraction along the axis", "height above the bottom (um)", "packing fraction");
        p.line(m.axial.position_um, m.axial.packing_fraction);
        p.write_png(at("profile_axial.png"));
    }
    write_profile(at("profile_wall.csv"), "wall_distance_um", m.wall);
    {
        Plot p("Packing fraction against the distance from the wall", "distance from the wall (um)", "packing fraction");
        p.line(m.wall.position_um, m.wall.packing_fraction);
        p.write_png(at("profile_wall.png"));
    }
    {
        std::ostringstream s;
        s << "id,coordination,wall_contacts\n";
        for (std::size_t i = 0; i < beads.size(); ++i) s << beads[i].id << ',' << m.coordination[i] << ',' << m.wall_contacts[i] << '\n';
        write_file_atomic(at("coordination.csv"), s.str());
        std::vector<double> z, count;
        for (std::size_t k = 0; k < m.core_coordination_histogram.size(); ++k) z.push_back(k), count.push_back(m.core_coordination_histogram[k]);
        Plot p("Coordination number (core)", "bead-bead contacts", "beads");
        p.bars(z, count, 0.8);
        p.write_png(at("coordination_histogram.png"));
    }
    {
        std::ostringstream s, v;
        s << "id_a,id_b,gap_um\n";
        for (const auto& k : m.contacts) s << k.id_a << ',' << k.id_b << ',' << k.gap_um << '\n';
        write_file_atomic(at("contacts.csv"), s.str());
        // Legacy VTK polydata: bead centres as points, contacts as lines (ParaView).
        std::unordered_map<std::int64_t, std::size_t> index;
        for (std::size_t i = 0; i < beads.size(); ++i) index[beads[i].id] = i;
        v << "# vtk DataFile Version 3.0\nTomoDEM contact network\nASCII\nDATASET POLYDATA\nPOINTS " << beads.size() << " double\n";
        for (const auto& b : beads) v << b.centre_um[0] << ' ' << b.centre_um[1] << ' ' << b.centre_um[2] << '\n';
        v << "LINES " << m.contacts.size() << ' ' << 3 * m.contacts.size() << '\n';
        for (const auto& k : m.contacts) v << "2 " << index[k.id_a] << ' ' << index[k.id_b] << '\n';
        v << "POINT_DATA " << beads.size() << "\nSCALARS radius_um double 1\nLOOKUP_TABLE default\n";
        for (const auto& b : beads) v << b.radius_um << '\n';
        v << "SCALARS coordination int 1\nLOOKUP_TABLE default\n";
        for (int z : m.coordination) v << z << '\n';
        write_file_atomic(at("contacts.vtk"), v.str());
    }
    nlohmann::json j;
    j["beads"] = beads.size();
    j["mean_radius_um"] = m.mean_radius_um;
    j["sd_radius_um"] = m.sd_radius_um;
    j["min_radius_um"] = m.min_radius_um;
    j["max_radius_um"] = m.max_radius_um;
    j["core_from_um"] = m.core_from_um;
    j["core_to_um"] = m.core_to_um;
    j["core_packing_fraction"] = m.core_packing_fraction;
    j["contact_gap_um"] = m.contact_gap_um;
    j["contacts"] = m.contacts.size();
    j["core_beads"] = m.core_beads;
    j["core_mean_coordination"] = m.core_mean_coordination;
    write_file_atomic(at("summary.json"), j.dump(2) + "\n");
    std::cout << "microstructure of " << beads.size() << " beads: packing fraction " << m.core_packing_fraction
              << " (core), mean coordination " << m.core_mean_coordination << " within " << m.contact_gap_um
              << " um; written to " << out << "/\n";
    return 0;
}

const CommandRegistration reg({"microstructure", "radius histogram, packing fraction profiles, coordination numbers",
                               R"(usage: tomodem microstructure BEADS.csv CONTAINER.json --out DIR [options]

Writes to DIR: radius_histogram.csv/.png, profile_axial.csv/.png (packing
fraction against the height above the bottom plane), profile_wall.csv/.png
(against the distance from the cylinder wall, within the core heights),
coordination.csv, coordination_histogram.png, contacts.csv, contacts.vtk
(the contact network for ParaView) and summary.json.

options:
  --gap-um G            beads closer than G count as touching (default 2% of the mean radius)
  --axial-bin-um B      axial profile bin (default a quarter of the mean radius)
  --wall-bin-um B       wall profile bin (default a twentieth of the mean radius)
  --radius-bins N       radius histogram bins (default: Freedman-Diaconis)
  --nominal-mean-um M --nominal-sd-um S   draw the nominal normal distribution)",
                               run});

}  // namespace
}  // namespace tomodem::cli
