#include "liggghts_run.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>
#include <vector>

namespace tomodem::testing {

std::string find_program(const std::string& name) {
    const char* path = std::getenv("PATH");
    std::stringstream ss(path ? path : "/usr/bin:/bin");
    std::string dir;
    while (std::getline(ss, dir, ':')) {
        const std::filesystem::path p = std::filesystem::path(dir) / name;
        if (::access(p.c_str(), X_OK) == 0) return p.string();
    }
    return "";
}

std::string run_liggghts(const std::filesystem::path& dir, int ranks, int timeout_s) {
    const std::string lig = find_program("liggghts");
    if (lig.empty()) return "liggghts is not installed (apt-get install --no-install-recommends liggghts)";
    std::string cmd = "cd '" + dir.string() + "' && timeout " + std::to_string(timeout_s) + " ";
    if (ranks > 1) {
        const std::string mpirun = find_program("mpirun");
        if (mpirun.empty()) return "mpirun is not installed (it comes with liggghts' openmpi)";
        cmd += mpirun + (::geteuid() == 0 ? " --allow-run-as-root" : "") +
               " --oversubscribe --mca mpi_yield_when_idle 1 -np " + std::to_string(ranks) + " ";
    }
    cmd += lig + " -in in.liggghts -log log.liggghts -echo none -screen run.screen > run.out 2>&1";
    const int rc = std::system(cmd.c_str());
    if (rc == 0) return "";
    std::ifstream log(dir / "log.liggghts");
    std::string line, tail;
    std::vector<std::string> lines;
    while (std::getline(log, line)) lines.push_back(line);
    for (std::size_t i = lines.size() > 15 ? lines.size() - 15 : 0; i < lines.size(); ++i) tail += lines[i] + "\n";
    return "liggghts failed (rc " + std::to_string(rc) + ") in " + dir.string() + ":\n" + tail;
}

std::filesystem::path fresh_dir(const std::string& name) {
    const auto d = std::filesystem::temp_directory_path() / ("tomodem_lig_" + name + "_" + std::to_string(::getpid()));
    std::filesystem::remove_all(d);
    std::filesystem::create_directories(d);
    return d;
}

Container paper_container(double hole_radius_um) {
    Container c;
    c.axis_point_um = {0, 0, 0};
    c.axis_dir = {0, 0, 1};
    c.radius_um = 3000;
    c.bottom_point_um = {0, 0, 0};
    c.bottom_normal = {0, 0, 1};
    c.hole_radius_um = hole_radius_um;
    c.hole_depth_um = hole_radius_um > 0 ? 1000 : 0;
    return c;
}

Scene small_hourglass(int n, std::uint32_t seed, double dt, double settle_s, double open_s, double hole_radius_um) {
    Scene s;
    s.material = {2500.0, 0.001, 0.0004, 0.95};
    s.container = paper_container(hole_radius_um);
    s.time_step_s = dt;
    s.snapshot_every_s = 0.01;
    s.phases = {{"settle", settle_s, HoleState::Closed}, {"open", open_s, HoleState::Open}};
    std::mt19937 rng(seed);
    std::normal_distribution<double> radius(275.0, 27.0);
    std::uniform_real_distribution<double> jitter(-20.0, 20.0);
    std::int64_t id = 1;
    // Beads in the hole tube, immobilised while it is closed.
    const std::vector<double> tube =
        hole_radius_um >= 940 ? std::vector<double>{-620.0, 0.0, 620.0} : std::vector<double>{0.0};
    for (double x : tube) {
        Bead b;
        b.id = id++;
        b.radius_um = 300;
        b.centre_um = {x, 0, -500};
        s.beads.push_back(b);
    }
    const double pitch = 800.0;
    for (int layer = 0; static_cast<int>(s.beads.size()) < n; ++layer) {
        const double off = (layer % 2) * pitch / 2;
        for (double x = -2400 + off; x <= 2400 && static_cast<int>(s.beads.size()) < n; x += pitch) {
            for (double y = -2400 + off; y <= 2400 && static_cast<int>(s.beads.size()) < n; y += pitch) {
                if (std::hypot(x, y) > 3000 - 400) continue;
                Bead b;
                b.id = id++;
                b.radius_um = std::clamp(radius(rng), 200.0, 350.0);
                b.centre_um = {x + jitter(rng), y + jitter(rng), 400 + layer * pitch};
                s.beads.push_back(b);
            }
        }
    }
    return s;
}

}  // namespace tomodem::testing
