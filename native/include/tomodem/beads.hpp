// Beads: the list of spheres every step passes on (CONTRACT.md, "Bead list").
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace tomodem {

enum class BeadStatus { Auto, Merged, Split, Manual, Flagged };

std::string to_string(BeadStatus s);
// Throws InvalidInput naming the value for an unknown status.
BeadStatus parse_bead_status(const std::string& s);

struct Bead {
    std::int64_t id = 0;                 // positive, unique in a list
    std::array<double, 3> centre_um{};   // x, y, z
    double radius_um = 0.0;
    BeadStatus status = BeadStatus::Auto;
    std::string flag_reason;             // "under_segmented", "bad_cut", "border", ...
    double quality = -1.0;               // < 0: not set
    std::array<double, 3> velocity_um_s{};
    std::array<double, 3> angular_velocity_rad_s{};
    bool fixed = false;
    std::string shape;                   // phantom truth: "sphere", "ellipsoid", ...
};

using BeadList = std::vector<Bead>;

}  // namespace tomodem
