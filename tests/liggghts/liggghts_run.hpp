// Shared by the LIGGGHTS cross-checks: find and run Debian's liggghts (under
// mpirun for several ranks) on an exported deck, and small scene builders.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

#include "tomodem/scene.hpp"

namespace tomodem::testing {

// Absolute path of a program on PATH, or "" if absent.
std::string find_program(const std::string& name);

// Runs `liggghts -in in.liggghts` in dir (with `mpirun -np ranks` if ranks > 1,
// adding --allow-run-as-root --oversubscribe as root). Returns "" on success,
// else a message with the tail of the log.
std::string run_liggghts(const std::filesystem::path& dir, int ranks, int timeout_s = 600);

// A fresh, empty folder under the system temp directory.
std::filesystem::path fresh_dir(const std::string& name);

// A container of the paper's size (R 3 mm, hole 1 mm deep) with its axis on z.
Container paper_container(double hole_radius_um);

// A small S4_5-like hourglass: n beads of radius N(275, 27) um (clipped to
// 200..350) on a jittered lattice above the bottom plate of
// paper_container(hole_radius_um), one to three of 300 um in the hole tube;
// e_n 0.001, t_n 0.4 ms, friction 0.95; settle closed for settle_s, then open
// for open_s.
Scene small_hourglass(int n, std::uint32_t seed, double dt, double settle_s, double open_s,
                      double hole_radius_um = 1000.0);

}  // namespace tomodem::testing
