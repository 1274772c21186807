// tomodem import-liggghts DUMP --out BEADS.csv: a LIGGGHTS custom dump (last
// frame or --timestep N) as the bead CSV of the contract (tomodem/liggghts.hpp).
#include <cstdio>

#include "command.hpp"
#include "tomodem/error.hpp"
#include "tomodem/io.hpp"
#include "tomodem/liggghts.hpp"

namespace tomodem::cli {
namespace {

int run(Args& a) {
    const std::string dump = a.positional(0, "DUMP");
    const std::string out = a.required("out");
    std::optional<std::int64_t> timestep;
    if (const auto t = a.integer("timestep")) {
        if (*t < 0) throw InvalidInput("--timestep: must be >= 0");
        timestep = *t;
    }
    const auto reference = a.option("reference");
    const double unit = a.number("length-unit-m", 1.0);
    if (!(unit > 0)) throw InvalidInput("--length-unit-m: must be > 0");
    a.finish(1);

    LiggghtsDumpFrame f = read_liggghts_dump(dump, timestep, unit);
    int missing = 0;
    if (reference) missing = carry_bead_provenance(f.beads, read_beads_csv(*reference));
    write_beads_csv(out, f.beads);
    std::printf("%s: %zu beads from timestep %lld (%d frames in %s)\n", out.c_str(), f.beads.size(),
                static_cast<long long>(f.timestep), f.frames_in_file, dump.c_str());
    if (reference && missing > 0) {
        std::fprintf(stderr, "tomodem import-liggghts: warning: %d beads have no id in %s (status auto)\n", missing,
                     reference->c_str());
    }
    return 0;
}

const CommandRegistration reg{
    Command{"import-liggghts", "read a LIGGGHTS dump back into the bead CSV (ids kept, um)",
            "usage: tomodem import-liggghts DUMP --out BEADS.csv [--timestep N] [--reference BEADS.csv]\n"
            "           [--length-unit-m U]\n"
            "\n"
            "DUMP: a LIGGGHTS/LAMMPS custom dump with columns id x y z and radius (or diameter),\n"
            "optionally vx vy vz omegax omegay omegaz, as written by an exported deck (post/*.dump).\n"
            "Reads the last frame, or the frame of timestep N. Lengths are converted from U metres\n"
            "(default 1: the SI decks of export-liggghts) to micrometres.\n"
            "\n"
            "  --reference BEADS.csv   copy status, flag_reason and quality by id (a simulation keeps\n"
            "                          provenance); otherwise status is auto\n"
            "\n"
            "Beads discharged during the run are absent from the dump and so from BEADS.csv.\n",
            run}};

}  // namespace
}  // namespace tomodem::cli
