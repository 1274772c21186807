// tomodem phantom: a synthetic tomograph with ground truth (CONTRACT.md,
// issue 3). Every named parameter of the phantom (tomodem/phantom.hpp) is an
// option of its own, spelled with dashes (--noise-sigma-gray 10).
#include <omp.h>

#include <iostream>
#include <string>

#include "command.hpp"
#include "progress_bar.hpp"
#include "tomodem/error.hpp"
#include "tomodem/output_lock.hpp"
#include "tomodem/phantom.hpp"

namespace tomodem::cli {
namespace {

std::string dashed(std::string s) {
    for (auto& ch : s)
        if (ch == '_') ch = '-';
    return s;
}

int run_phantom(Args& a) {
    const std::string preset = a.required("preset");
    const auto seed = a.integer("seed");
    if (!seed) throw InvalidInput("phantom: option --seed is required (see tomodem phantom --help)");
    if (*seed < 0) throw InvalidInput("--seed: " + std::to_string(*seed) + " must not be negative");
    const std::string out = a.required("out");
    const auto voxel = a.number("voxel-um");
    const bool after = a.flag("after-opening");
    const auto threads = a.integer("threads");
    auto dem = a.option("dem-preset");
    PhantomSpec spec = phantom_preset(preset, voxel);
    spec.seed = static_cast<std::uint64_t>(*seed);
    if (dem) spec.dem_preset = *dem;
    for (const auto& p : phantom_parameters(spec)) {
        const std::string name = dashed(p.name);
        if (const auto* d = std::get_if<double*>(&p.value)) {
            if (auto v = a.number(name)) **d = *v;
        } else if (auto v = a.integer(name)) {
            if (*v < -2147483647LL || *v > 2147483647LL) throw InvalidInput("--" + name + ": out of range");
            *std::get<int*>(p.value) = static_cast<int>(*v);
        }
    }
    a.finish(0);
    if (threads) {
        if (*threads < 1) throw InvalidInput("--threads: must be at least 1");
        omp_set_num_threads(static_cast<int>(*threads));
    }
    validate_phantom_spec(spec);
    const OutputFolderLock lock(out, "phantom");  // one run per --out folder (docs/reliability.md)
    write_phantom(spec, out, after, Progress(terminal_progress(), "phantom"));
    std::cout << "phantom " << preset << " (seed " << *seed << ") written to " << out << "\n";
    return 0;
}

std::string usage() {
    std::string u = R"(usage: tomodem phantom --preset NAME --seed N --out DIR [--voxel-um S] [--after-opening]
                       [--threads T] [--dem-preset S4_5] [--PARAMETER VALUE ...]

A synthetic tomograph of glass beads poured into the hourglass container of
Tsukahara et al. (2008), with its ground truth. Writes
  DIR/tomogram.tif     8-bit calibrated stack (ImageJ), streamed slab by slab
  DIR/truth.csv        the beads (volume-equivalent radius, centroid, shape)
  DIR/container.json   the container (CONTRACT.md)
  DIR/params.json      every parameter, the seed, bubbles and ellipsoids
and with --after-opening (the packing after a DEM run with the hole open,
same ids, discharged beads removed; scene preset --dem-preset, default the
preset's Table II row)
  DIR/tomogram_after.tif, DIR/truth_after.csv
Same seed, same bytes, whatever --threads.

presets: tiny small medium 3_1 3_2 3_3 4_5 3b_1 3b_3 4b_1 4b_2 4b_3
--voxel-um S renders any preset at voxel size S (the physics stays; PSF, ring
and splash sizes follow the voxel). docs/phantom.md describes each parameter.

parameters (defaults of the preset 4_5):
)";
    PhantomSpec s = phantom_preset("4_5");
    for (const auto& p : phantom_parameters(s)) {
        std::string line = "  --" + dashed(p.name);
        std::string def;
        if (const auto* d = std::get_if<double*>(&p.value)) {
            def = std::to_string(**d);
            while (def.size() > 1 && def.back() == '0') def.pop_back();
            if (def.back() == '.') def.pop_back();
        } else {
            def = std::to_string(*std::get<int*>(p.value));
        }
        line += " " + def;
        if (line.size() < 34) line.resize(34, ' ');
        else line += "  ";
        u += line + p.help + "\n";
    }
    u.pop_back();
    return u;
}

const CommandRegistration reg({
    "phantom",
    "synthetic tomograph with ground truth (packing + X-ray artifacts)",
    usage(),
    run_phantom,
});

}  // namespace
}  // namespace tomodem::cli
