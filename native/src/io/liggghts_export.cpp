// The LIGGGHTS 3.8 deck of a scene (liggghts.hpp, docs/liggghts.md): SI units
// (m, s, kg), beads as a data file, the container as STL meshes (cylinder,
// bottom plate with the hole, hole tube, shutter as its own wall fix that is
// removed when the hole opens), hooke/stiffness with tangential history per
// pair of atom types, the phases as consecutive runs and dumps at the scene's
// snapshot times.
#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "tomodem/error.hpp"
#include "tomodem/io.hpp"
#include "tomodem/liggghts.hpp"
#include "tomodem/version.hpp"

namespace tomodem {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kUm = 1e-6;  // metres per micrometre

Vec3 add(const Vec3& a, const Vec3& b) {
    return {a[0] + b[0], a[1] + b[1], a[2] + b[2]};
}
Vec3 sub(const Vec3& a, const Vec3& b) {
    return {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
}
Vec3 mul(const Vec3& a, double s) {
    return {a[0] * s, a[1] * s, a[2] * s};
}
double dot(const Vec3& a, const Vec3& b) {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
Vec3 cross(const Vec3& a, const Vec3& b) {
    return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double norm(const Vec3& a) {
    return std::sqrt(dot(a, a));
}
Vec3 unit(const Vec3& a, const std::string& what) {
    const double l = norm(a);
    if (!(l > 0.0) || !std::isfinite(l)) throw InvalidInput("scene container." + what + " is not a direction");
    return mul(a, 1.0 / l);
}

// Two unit vectors completing d to a right-handed orthonormal frame.
std::pair<Vec3, Vec3> frame_of(const Vec3& d) {
    const Vec3 e = std::fabs(d[0]) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
    const Vec3 u = mul(cross(d, e), 1.0 / norm(cross(d, e)));
    return {u, cross(d, u)};
}

struct Triangle {
    Vec3 a, b, c;
};

// A triangle mesh in micrometres; written as ASCII STL in metres.
struct Mesh {
    std::vector<Triangle> tris;
    // Adds the quad p00 p10 p11 p01 as two triangles.
    void quad(const Vec3& p00, const Vec3& p10, const Vec3& p11, const Vec3& p01) {
        tris.push_back({p00, p10, p11});
        tris.push_back({p00, p11, p01});
    }
    std::string stl(const std::string& name) const {
        std::ostringstream o;
        o.precision(12);
        o << "solid " << name << '\n';
        for (const auto& t : tris) {
            Vec3 nrm = cross(sub(t.b, t.a), sub(t.c, t.a));
            const double l = norm(nrm);
            nrm = l > 0 ? mul(nrm, 1.0 / l) : Vec3{0, 0, 1};
            o << "facet normal " << nrm[0] << ' ' << nrm[1] << ' ' << nrm[2] << "\n outer loop\n";
            for (const Vec3* p : {&t.a, &t.b, &t.c}) {
                o << "  vertex " << (*p)[0] * kUm << ' ' << (*p)[1] * kUm << ' ' << (*p)[2] * kUm << '\n';
            }
            o << " endloop\nendfacet\n";
        }
        o << "endsolid " << name << '\n';
        return o.str();
    }
    void extend(Vec3& lo, Vec3& hi) const {
        for (const auto& t : tris) {
            for (const Vec3* p : {&t.a, &t.b, &t.c}) {
                for (int k = 0; k < 3; ++k) {
                    lo[k] = std::min(lo[k], (*p)[k]);
                    hi[k] = std::max(hi[k], (*p)[k]);
                }
            }
        }
    }
};

// The container, resolved: unit vectors and the hole centre in the plane.
struct Geometry {
    Vec3 axis_point, axis, bottom_point, normal, hole_centre;
    double radius = 0, hole_radius = 0, hole_depth = 0;
    // Signed height above the bottom plane.
    double height(const Vec3& x) const { return dot(sub(x, bottom_point), normal); }
    double axis_distance(const Vec3& x) const {
        const Vec3 d = sub(x, axis_point);
        return norm(sub(d, mul(axis, dot(d, axis))));
    }
    double hole_axis_distance(const Vec3& x) const {
        const Vec3 d = sub(x, hole_centre);
        return norm(sub(d, mul(normal, dot(d, normal))));
    }
};

Geometry resolve(const Container& c) {
    Geometry g;
    g.axis_point = c.axis_point_um;
    g.axis = unit(c.axis_dir, "axis_dir");
    g.bottom_point = c.bottom_point_um;
    g.normal = unit(c.bottom_normal, "bottom_normal");
    g.radius = c.radius_um;
    g.hole_radius = c.hole_radius_um;
    g.hole_depth = c.hole_depth_um;
    if (!(g.radius > 0.0) || !std::isfinite(g.radius)) throw InvalidInput("scene container.radius_um must be positive");
    if (!(g.hole_radius >= 0.0) || g.hole_radius >= g.radius) {
        throw InvalidInput("scene container.hole_radius_um = " + std::to_string(g.hole_radius) +
                           " must lie in [0, radius_um)");
    }
    if (g.hole_radius > 0.0 && !(g.hole_depth > 0.0)) {
        throw InvalidInput("scene container.hole_depth_um must be positive when there is a hole");
    }
    if (dot(g.axis, g.normal) < 0.5) {
        throw InvalidInput("scene container: axis_dir and bottom_normal differ by more than 60 degrees");
    }
    // The hole centre, projected onto the bottom plane.
    const Vec3 h = c.hole_center();
    g.hole_centre = sub(h, mul(g.normal, g.height(h)));
    return g;
}

std::string where_bead(const Bead& b) {
    return "scene bead id " + std::to_string(b.id);
}

void validate(const Scene& s, const Geometry& g, double dt) {
    std::set<std::int64_t> ids;
    for (const Bead& b : s.beads) {
        for (double v : {b.centre_um[0], b.centre_um[1], b.centre_um[2], b.velocity_um_s[0], b.velocity_um_s[1],
                         b.velocity_um_s[2], b.angular_velocity_rad_s[0], b.angular_velocity_rad_s[1],
                         b.angular_velocity_rad_s[2]}) {
            if (!std::isfinite(v)) throw InvalidInput(where_bead(b) + ": non-finite position or velocity");
        }
        if (!(b.radius_um > 0.0) || !std::isfinite(b.radius_um))
            throw InvalidInput(where_bead(b) + ": radius must be positive");
        if (b.id <= 0) throw InvalidInput(where_bead(b) + ": id must be positive");
        if (!ids.insert(b.id).second) throw InvalidInput(where_bead(b) + ": duplicate id");
        const double z = g.height(b.centre_um);
        const bool in_cylinder = z >= 0.0 && g.axis_distance(b.centre_um) <= g.radius;
        const bool in_tube =
            g.hole_radius > 0.0 && z < 0.0 && z >= -g.hole_depth && g.hole_axis_distance(b.centre_um) <= g.hole_radius;
        if (!in_cylinder && !in_tube) throw InvalidInput(where_bead(b) + ": centre lies outside the container");
    }
    if (!(dt > 0.0) || !std::isfinite(dt)) throw InvalidInput("scene time_step_s must be positive");
    if (s.phases.empty()) throw InvalidInput("scene has no phases");
    bool opened = false;
    for (const Phase& p : s.phases) {
        if (!(p.duration_s > 0.0) || !std::isfinite(p.duration_s)) {
            throw InvalidInput("scene phase '" + p.name + "': duration_s must be positive");
        }
        if (std::llround(p.duration_s / dt) < 1)
            throw InvalidInput("scene phase '" + p.name + "' is shorter than one step");
        if (p.hole == HoleState::Open)
            opened = true;
        else if (opened) {
            throw InvalidInput("scene phase '" + p.name +
                               "': LIGGGHTS export supports closed phases only before the first open one");
        }
    }
    for (double v : s.gravity_m_s2) {
        if (!std::isfinite(v)) throw InvalidInput("scene gravity_m_s2 is not finite");
    }
}

// Polygon segments whose facet sag stays within 1% of the smallest radius
// (a few um, the scale of a fitted radius's uncertainty; finer meshes cost
// LIGGGHTS time in proportion to their triangles).
int circle_segments_for(double radius, double r_min, int requested) {
    if (requested > 0) return std::max(requested, 8);
    const double sag = 0.01 * r_min;
    int n = 48;
    while (n < 4096 && radius * (1.0 - std::cos(kPi / n)) > sag) n += 8;
    return n;
}

struct Meshes {
    Mesh cylinder, bottom, tube, shutter;
};

Meshes build_meshes(const Geometry& g, const Scene& s, int nseg, double headroom_radii) {
    double r_max = 0.0, top = -1e300;
    for (const Bead& b : s.beads) {
        r_max = std::max(r_max, b.radius_um);
        top = std::max(top, dot(sub(b.centre_um, g.axis_point), g.axis));
    }
    Meshes m;
    // Cylinder: strips along the axis from just below the bottom plane to the
    // headroom above the highest bead.
    const auto [u, v] = frame_of(g.axis);
    const double an = dot(g.axis, g.normal);
    const double s_top = top + headroom_radii * r_max;
    const double arc = 2.0 * kPi * g.radius / nseg;
    std::vector<double> s_lo(nseg);
    double s_min = 1e300;
    for (int k = 0; k < nseg; ++k) {
        const double phi = 2.0 * kPi * k / nseg;
        const Vec3 w = add(mul(u, std::cos(phi)), mul(v, std::sin(phi)));
        const double s_plane = (dot(g.normal, sub(g.bottom_point, g.axis_point)) - g.radius * dot(g.normal, w)) / an;
        s_lo[k] = s_plane - 2.0 * r_max / an;
        s_min = std::min(s_min, s_lo[k]);
    }
    const int rows = std::clamp(static_cast<int>(std::ceil((s_top - s_min) / (8.0 * arc))), 1, 400);
    const auto cyl_point = [&](int k, int j) {
        const int kk = k % nseg;
        const double phi = 2.0 * kPi * kk / nseg;
        const Vec3 w = add(mul(u, std::cos(phi)), mul(v, std::sin(phi)));
        const double sv = s_lo[kk] + (s_top - s_lo[kk]) * j / rows;
        return add(g.axis_point, add(mul(w, g.radius), mul(g.axis, sv)));
    };
    for (int k = 0; k < nseg; ++k) {
        for (int j = 0; j < rows; ++j) {
            m.cylinder.quad(cyl_point(k, j), cyl_point(k + 1, j), cyl_point(k + 1, j + 1), cyl_point(k, j + 1));
        }
    }

    // Bottom plate: an annulus around the hole reaching past the cylinder.
    const auto [un, vn] = frame_of(g.normal);
    const auto ring_point = [&](const Vec3& centre, double rho, int k) {
        const double phi = 2.0 * kPi * (k % nseg) / nseg;
        return add(centre, add(mul(un, rho * std::cos(phi)), mul(vn, rho * std::sin(phi))));
    };
    const Vec3 axis_foot = [&] {
        const double t = dot(g.normal, sub(g.bottom_point, g.axis_point)) / an;
        return add(g.axis_point, mul(g.axis, t));
    }();
    const double r_out = g.radius / an + norm(sub(g.hole_centre, axis_foot)) + 2.0 * r_max;
    std::vector<double> rings;
    double rho = g.hole_radius > 0.0 ? g.hole_radius : r_out / 32.0;
    const double growth = 1.0 + 8.0 * kPi / nseg;
    while (rho < r_out) {
        rings.push_back(rho);
        rho = std::max(rho * growth, rho + arc);
    }
    rings.push_back(r_out);
    if (g.hole_radius <= 0.0) {  // no hole: close the centre with a fan
        for (int k = 0; k < nseg; ++k) {
            m.bottom.tris.push_back(
                {g.hole_centre, ring_point(g.hole_centre, rings[0], k), ring_point(g.hole_centre, rings[0], k + 1)});
        }
    }
    for (std::size_t i = 0; i + 1 < rings.size(); ++i) {
        for (int k = 0; k < nseg; ++k) {
            m.bottom.quad(ring_point(g.hole_centre, rings[i], k), ring_point(g.hole_centre, rings[i + 1], k),
                          ring_point(g.hole_centre, rings[i + 1], k + 1), ring_point(g.hole_centre, rings[i], k + 1));
        }
    }

    if (g.hole_radius > 0.0) {
        // Hole tube along -normal, sharing the plate's inner ring; shutter disc at its end.
        const double harc = 2.0 * kPi * g.hole_radius / nseg;
        const int trows = std::clamp(static_cast<int>(std::ceil(g.hole_depth / (8.0 * harc))), 1, 400);
        for (int k = 0; k < nseg; ++k) {
            for (int j = 0; j < trows; ++j) {
                const Vec3 c0 = sub(g.hole_centre, mul(g.normal, g.hole_depth * j / trows));
                const Vec3 c1 = sub(g.hole_centre, mul(g.normal, g.hole_depth * (j + 1) / trows));
                m.tube.quad(ring_point(c0, g.hole_radius, k), ring_point(c1, g.hole_radius, k),
                            ring_point(c1, g.hole_radius, k + 1), ring_point(c0, g.hole_radius, k + 1));
            }
        }
        const Vec3 sc = sub(g.hole_centre, mul(g.normal, g.hole_depth));
        for (int k = 0; k < nseg; ++k) {
            m.shutter.tris.push_back({sc, ring_point(sc, g.hole_radius, k + 1), ring_point(sc, g.hole_radius, k)});
        }
    }
    return m;
}

// Shortest text that reads back as the same double.
std::string g17(double v) {
    char buf[40];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, r.ptr);
}

// "fix ID all property/global NAME peratomtypepair T" + the matrix, one row per
// continued line.
std::string type_pair_property(const std::string& id, const std::string& name, int T, const std::vector<double>& m) {
    std::ostringstream o;
    o << "fix " << id << " all property/global " << name << " peratomtypepair " << T;
    for (int i = 0; i < T; ++i) {
        o << " &\n   ";
        for (int j = 0; j < T; ++j) o << ' ' << g17(m[static_cast<std::size_t>(i) * T + j]);
    }
    o << '\n';
    return o.str();
}

const char* kDumpColumns = "id type radius x y z vx vy vz omegax omegay omegaz";
const char* kDumpFormat = "\"%d %d %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g\"";

// A phase name as a file name: letters, digits, '-' and '_' kept.
std::string phase_file(const std::string& name) {
    std::string f;
    for (char c : name) f += (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_') ? c : '_';
    if (f.empty() || f == "final" || f == "snapshots") f = "phase_" + f;
    return f;
}

// tangential_damping is on by default in hooke/stiffness; said explicitly in
// pair_style, where the keyword is accepted before the wall list is not.
std::string wall_model() {
    return "model hooke/stiffness tangential history";
}

}  // namespace

std::vector<bool> initially_frozen_beads(const Scene& scene) {
    std::vector<bool> frozen(scene.beads.size(), false);
    if (scene.phases.empty() || scene.phases.front().hole != HoleState::Closed) return frozen;
    const Vec3 n = unit(scene.container.bottom_normal, "bottom_normal");
    for (std::size_t i = 0; i < scene.beads.size(); ++i) {
        frozen[i] = dot(sub(scene.beads[i].centre_um, scene.container.bottom_point_um), n) < 0.0;
    }
    return frozen;
}

LiggghtsExport export_liggghts(const Scene& scene, const std::string& dir, const LiggghtsExportOptions& options) {
    const Geometry g = resolve(scene.container);
    const double dt = options.time_step_s > 0.0 ? options.time_step_s : scene.time_step_s;
    validate(scene, g, dt);
    const std::vector<bool> frozen = initially_frozen_beads(scene);

    LiggghtsExport x;
    x.binning = bin_radii_for_liggghts(scene, frozen, options);
    x.time_step_s = dt;
    x.n_frozen = static_cast<int>(std::count(frozen.begin(), frozen.end(), true));
    const LiggghtsBinning& bin = x.binning;

    double r_min = 1e300, r_max = 0.0, r_sum = 0.0;
    for (const Bead& b : scene.beads) {
        r_min = std::min(r_min, b.radius_um);
        r_max = std::max(r_max, b.radius_um);
        r_sum += b.radius_um;
    }
    const double r_mean = r_sum / scene.beads.size();
    x.circle_segments = circle_segments_for(g.radius, r_min, options.circle_segments);
    x.facet_sag_um = g.radius * (1.0 - std::cos(kPi / x.circle_segments));
    const Meshes meshes = build_meshes(g, scene, x.circle_segments, options.headroom_radii);
    const bool has_hole = g.hole_radius > 0.0;

    // Simulation box: every mesh and bead, a margin, and room below the shutter
    // for the beads that drain out before the massflow fix deletes them.
    Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
    for (const Mesh* mesh : {&meshes.cylinder, &meshes.bottom, &meshes.tube, &meshes.shutter}) mesh->extend(lo, hi);
    for (const Bead& b : scene.beads) {
        for (int k = 0; k < 3; ++k) {
            lo[k] = std::min(lo[k], b.centre_um[k] - b.radius_um);
            hi[k] = std::max(hi[k], b.centre_um[k] + b.radius_um);
        }
    }
    for (int k = 0; k < 3; ++k) {
        lo[k] -= 4.0 * r_max;
        hi[k] += 4.0 * r_max;
    }

    namespace fs = std::filesystem;
    std::error_code ec;
    fs::create_directories(fs::path(dir) / "meshes", ec);
    if (!ec) fs::create_directories(fs::path(dir) / "post", ec);
    if (ec) throw IoError("cannot create " + dir + ": " + ec.message());
    const auto write = [&](const std::string& rel, const std::string& text) {
        write_file_atomic((fs::path(dir) / rel).string(), text);
        x.files.push_back(rel);
    };

    // Beads: data file in SI units.
    {
        std::ostringstream o;
        o << "LIGGGHTS data file written by TomoDEM " << version() << " (atom_style granular, SI units)\n\n"
          << scene.beads.size() << " atoms\n"
          << bin.n_types << " atom types\n\n";
        o << g17(lo[0] * kUm) << ' ' << g17(hi[0] * kUm) << " xlo xhi\n"
          << g17(lo[1] * kUm) << ' ' << g17(hi[1] * kUm) << " ylo yhi\n"
          << g17(lo[2] * kUm) << ' ' << g17(hi[2] * kUm) << " zlo zhi\n\nAtoms\n\n";
        for (std::size_t i = 0; i < scene.beads.size(); ++i) {
            const Bead& b = scene.beads[i];
            o << b.id << ' ' << bin.bead_type[i] << ' ' << g17(2.0 * b.radius_um * kUm) << ' '
              << g17(scene.material.density_kg_m3) << ' ' << g17(b.centre_um[0] * kUm) << ' '
              << g17(b.centre_um[1] * kUm) << ' ' << g17(b.centre_um[2] * kUm) << '\n';
        }
        o << "\nVelocities\n\n";
        for (std::size_t i = 0; i < scene.beads.size(); ++i) {
            const Bead& b = scene.beads[i];
            const double f = frozen[i] ? 0.0 : 1.0;  // immobilised beads start at rest
            o << b.id << ' ' << g17(f * b.velocity_um_s[0] * kUm) << ' ' << g17(f * b.velocity_um_s[1] * kUm) << ' '
              << g17(f * b.velocity_um_s[2] * kUm) << ' ' << g17(f * b.angular_velocity_rad_s[0]) << ' '
              << g17(f * b.angular_velocity_rad_s[1]) << ' ' << g17(f * b.angular_velocity_rad_s[2]) << '\n';
        }
        write("beads.data", o.str());
    }
    write("meshes/cylinder.stl", meshes.cylinder.stl("cylinder"));
    write("meshes/bottom.stl", meshes.bottom.stl("bottom"));
    if (has_hole) {
        write("meshes/tube.stl", meshes.tube.stl("tube"));
        write("meshes/shutter.stl", meshes.shutter.stl("shutter"));
    }

    // The deck.
    const std::int64_t snap =
        scene.snapshot_every_s > 0.0 ? std::max<std::int64_t>(1, std::llround(scene.snapshot_every_s / dt)) : 0;
    x.snapshot_every_steps = snap;
    std::ostringstream d;
    d << "# LIGGGHTS 3.8 deck written by TomoDEM " << version() << " (export-liggghts).\n"
      << "# Run in this folder: mpirun -np 2 liggghts -in in.liggghts   (README.md)\n"
      << "# Units SI: metres, seconds, kilograms. Frame: the tomograph's (bead CSV in um = 1e-6 m).\n"
      << "# Contact law: linear spring-dashpot per pair of atom types, " << bin.bins.size() << " radius bins;\n"
      << "# worst pair error e_n " << bin.max_error_e_n << ", t_n " << bin.max_error_t_n << " (export.json).\n\n";
    d << "atom_style granular\natom_modify map array\nboundary f f f\nnewton off\n"
         "communicate single vel yes\nunits si\nprocessors * * *\n\nread_data beads.data\n\n";
    d << "neighbor " << g17(0.2 * r_mean * kUm) << " bin\nneigh_modify delay 0\n\n";
    d << "# Per type pair: k in N/m; gamma in 1/s, multiplied by the pair's m_eff (hooke/stiffness).\n";
    d << type_pair_property("kn", "kn", bin.n_types, bin.k_n);
    d << type_pair_property("kt", "kt", bin.n_types, bin.k_t);
    d << type_pair_property("gn", "gamman", bin.n_types, bin.gamma_n);
    d << type_pair_property("gt", "gammat", bin.n_types, bin.gamma_t);
    d << type_pair_property(
        "mu", "coefficientFriction", bin.n_types,
        std::vector<double>(static_cast<std::size_t>(bin.n_types) * bin.n_types, scene.material.friction));
    d << "\npair_style gran " << wall_model() << " tangential_damping on\npair_coeff * *\n\n";
    d << "timestep " << g17(dt) << "\n";
    const double gmag = norm(scene.gravity_m_s2);
    if (gmag > 0.0) {
        d << "fix gravity all gravity " << g17(gmag) << " vector " << g17(scene.gravity_m_s2[0] / gmag) << ' '
          << g17(scene.gravity_m_s2[1] / gmag) << ' ' << g17(scene.gravity_m_s2[2] / gmag) << "\n";
    }
    d << "\n# Container (wall type " << bin.wall_type << ")\n";
    d << "fix cylinder all mesh/surface file meshes/cylinder.stl type " << bin.wall_type << "\n";
    d << "fix bottom all mesh/surface file meshes/bottom.stl type " << bin.wall_type << "\n";
    if (has_hole) {
        d << "fix tube all mesh/surface file meshes/tube.stl type " << bin.wall_type << "\n";
        d << "fix shutter_mesh all mesh/surface file meshes/shutter.stl type " << bin.wall_type << "\n";
    }
    // LIGGGHTS 3.8 allows one mesh wall fix: while the hole is closed it holds
    // the shutter too; opening replaces it by one without (the tangential
    // history of bead-wall contacts restarts then, docs/liggghts.md).
    const std::string open_walls =
        has_hole ? "mesh n_meshes 3 meshes cylinder bottom tube" : "mesh n_meshes 2 meshes cylinder bottom";
    const std::string closed_walls = "mesh n_meshes 4 meshes cylinder bottom tube shutter_mesh";
    const bool first_closed = scene.phases.front().hole == HoleState::Closed;
    bool shutter_on = has_hole && first_closed;
    d << "fix walls all wall/gran " << wall_model() << ' ' << (shutter_on ? closed_walls : open_walls) << "\n";
    std::vector<int> frozen_types;
    for (const auto& b : bin.bins) {
        if (b.frozen_type) frozen_types.push_back(b.frozen_type);
    }
    d << "\n# Beads below the bottom plane are immobilised while the hole is closed\n"
         "# (fix freeze also makes LIGGGHTS treat them as of infinite mass, as TomoDEM does).\n";
    if (!frozen_types.empty()) {
        d << "group frozen type";
        for (int t : frozen_types) d << ' ' << t;
        d << "\ngroup mobile subtract all frozen\nfix freeze frozen freeze\nfix integrate mobile nve/sphere\n";
    } else {
        d << "fix integrate all nve/sphere\n";
    }
    d << "\ncompute rke all erotate/sphere\nthermo_style custom step time atoms ke c_rke\n";
    const std::int64_t thermo_every = snap > 0 ? snap : std::max<std::int64_t>(1, std::llround(0.01 / dt));
    d << "thermo " << thermo_every << "\nthermo_modify lost ignore norm no\n\n";
    if (snap > 0) {
        d << "# Snapshots every " << g17(scene.snapshot_every_s) << " s\n";
        d << "dump snapshots all custom " << snap << " post/snapshots.dump " << kDumpColumns << "\n";
        d << "dump_modify snapshots sort id format " << kDumpFormat << "\n";
    }
    std::int64_t steps = 0;
    bool frozen_on = !frozen_types.empty();
    bool drain_on = false;
    for (const Phase& p : scene.phases) {
        const std::int64_t n = std::llround(p.duration_s / dt);
        d << "\n# Phase '" << p.name << "': " << g17(p.duration_s) << " s, hole "
          << (p.hole == HoleState::Closed ? "closed" : "open") << "\n";
        if (p.hole == HoleState::Open) {
            if (shutter_on) {
                d << "unfix walls\nfix walls all wall/gran " << wall_model() << ' ' << open_walls << "\n";
                shutter_on = false;
            }
            if (frozen_on) {
                d << "unfix freeze\n";
                for (const auto& b : bin.bins) {
                    if (b.frozen_type) d << "set type " << b.frozen_type << " type " << b.type << "\n";
                }
                d << "unfix integrate\nfix integrate all nve/sphere\n";
                frozen_on = false;
            }
        }
        if (p.hole == HoleState::Open && has_hole && !drain_on) {
            // Beads whose centre falls through the shutter level have left
            // (CONTRACT.md): a mesh at that level counts and deletes them.
            const Vec3 nn = g.normal;
            d << "fix drain_mesh all mesh/surface file meshes/shutter.stl type " << bin.wall_type << "\n";
            d << "fix drain all massflow/mesh mesh drain_mesh count once vec_side " << g17(-nn[0]) << ' ' << g17(-nn[1])
              << ' ' << g17(-nn[2]) << " delete_atoms yes\n";
            drain_on = true;
        }
        d << "run " << n << "\n";
        steps += n;
        d << "write_dump all custom post/" << phase_file(p.name) << ".dump " << kDumpColumns
          << " modify sort id format " << kDumpFormat << "\n";
    }
    d << "write_dump all custom post/final.dump " << kDumpColumns << " modify sort id format " << kDumpFormat << "\n";
    x.total_steps = steps;
    write("in.liggghts", d.str());

    // Report.
    nlohmann::ordered_json j;
    j["tomodem_version"] = version();
    j["units"] = "SI (m, s, kg); bead CSV micrometres = 1e-6 m";
    j["time_step_s"] = dt;
    j["total_steps"] = steps;
    j["snapshot_every_steps"] = snap;
    j["n_beads"] = scene.beads.size();
    j["n_frozen"] = x.n_frozen;
    j["n_types"] = bin.n_types;
    j["wall_type"] = bin.wall_type;
    j["tolerance_rel"] = bin.tolerance_rel;
    j["within_tolerance"] = bin.within_tolerance;
    j["max_error_e_n"] = bin.max_error_e_n;
    j["max_error_t_n"] = bin.max_error_t_n;
    j["max_error_e_t"] = bin.max_error_e_t;
    j["max_error_t_t"] = bin.max_error_t_t;
    j["mass_ratio_limit"] = bin.mass_ratio_limit;
    j["circle_segments"] = x.circle_segments;
    j["facet_sag_um"] = x.facet_sag_um;
    j["material"] = {{"density_kg_m3", scene.material.density_kg_m3},
                     {"restitution", scene.material.restitution},
                     {"contact_time_s", scene.material.contact_time_s},
                     {"friction", scene.material.friction},
                     {"tangential_restitution", liggghts_tangential_restitution(scene.material)},
                     {"tangential_contact_time_s", liggghts_tangential_contact_time_s(scene.material)}};
    auto bins = nlohmann::ordered_json::array();
    for (const auto& b : bin.bins) {
        bins.push_back({{"type", b.type},
                        {"frozen_type", b.frozen_type},
                        {"r_min_um", b.r_min_um},
                        {"r_max_um", b.r_max_um},
                        {"n_beads", b.n_beads},
                        {"n_frozen", b.n_frozen}});
    }
    j["bins"] = bins;
    x.files.push_back("export.json");
    x.files.push_back("README.md");
    j["files"] = x.files;
    write_file_atomic((fs::path(dir) / "export.json").string(), j.dump(2) + "\n");

    std::ostringstream r;
    r << "# LIGGGHTS deck exported by TomoDEM " << version() << "\n\n"
      << "Run it in this folder with LIGGGHTS 3.8 (Debian: `apt-get install liggghts`):\n\n"
      << "    mpirun -np 2 liggghts -in in.liggghts          # 2 MPI ranks\n"
      << "    liggghts -in in.liggghts                       # one core\n"
      << "    mpirun --allow-run-as-root --oversubscribe -np 2 liggghts -in in.liggghts   # as root\n\n"
      << "and read the result back into the bead CSV of TomoDEM:\n\n"
      << "    ./tomodem import-liggghts post/final.dump --out final.csv\n"
      << "    ./tomodem compare final_tomodem.csv final.csv --pair id\n\n"
      << "## Files\n\n"
      << "- `in.liggghts`: the input deck (units si: m, s, kg; the tomograph's frame).\n"
      << "- `beads.data`: " << scene.beads.size() << " beads (id, type, diameter, density, x y z; velocities).\n"
      << "- `meshes/`: the container as STL (m): cylinder, bottom plate"
      << (has_hole ? " with the hole, hole tube, shutter (its own wall fix, removed when the hole opens)" : "") << "; "
      << x.circle_segments << " segments per circle, facet sag " << x.facet_sag_um << " um.\n"
      << "- `post/`: dumps written by the run: `snapshots.dump` every " << snap << " steps"
      << " (" << scene.snapshot_every_s << " s), `<phase>.dump` at the end of each phase, `final.dump`.\n"
      << "- `export.json`: the radius bins, atom types and contact-law errors.\n\n"
      << "## Run\n\n"
      << "Step " << dt << " s, " << steps << " steps in " << scene.phases.size() << " phases:\n\n";
    for (const Phase& p : scene.phases) {
        r << "- `" << p.name << "`: " << p.duration_s << " s, hole "
          << (p.hole == HoleState::Closed ? "closed (shutter wall on; beads below the bottom plane frozen)"
                                          : "open (shutter removed, every bead free)")
          << "\n";
    }
    r << "\nBeads whose centre crosses the shutter level once the hole is open are counted and deleted by\n"
         "`fix drain` (massflow/mesh); the discharged count is the initial number of atoms minus the\n"
         "atoms in `final.dump`.\n\n"
      << "## Contact law\n\n"
      << "TomoDEM gives every pair exactly e_n = " << scene.material.restitution
      << " and t_n = " << scene.material.contact_time_s << " s (k = m_eff (pi^2 + ln^2 e)/t^2,\n"
      << "gamma = -2 m_eff ln(e)/t). LIGGGHTS sets k per pair of atom types, so the radii are binned into "
      << bin.bins.size() << " types\n(+" << (bin.n_types - 1 - static_cast<int>(bin.bins.size()))
      << " frozen variants, type " << bin.wall_type << " for the walls). Worst pair error: e_n "
      << bin.max_error_e_n * 100 << " %, t_n " << bin.max_error_t_n * 100 << " %, e_t " << bin.max_error_e_t * 100
      << " %, t_t " << bin.max_error_t_t * 100 << " %\n(tolerance " << bin.tolerance_rel * 100
      << " %: " << (bin.within_tolerance ? "met" : "NOT met; raise --max-bins, see docs/liggghts.md") << ").\n\n"
      << "LIGGGHTS integrates the dashpot with velocity Verlet: at steps above ~t_n/100 it dissipates\n"
         "more than the requested e_n (see docs/liggghts.md); export with --time-step-s 1e-6 to compare.\n";
    write_file_atomic((fs::path(dir) / "README.md").string(), r.str());
    return x;
}

}  // namespace tomodem
