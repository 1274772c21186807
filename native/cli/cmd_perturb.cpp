// tomodem perturb BEADS.csv --type I|II|III --eps-um E --seed N --out OUT.csv:
// the perturbations of Sec. V of Tsukahara et al. 2008 (tomodem/perturb.hpp).
#include <cstdio>

#include "command.hpp"
#include "tomodem/error.hpp"
#include "tomodem/io.hpp"
#include "tomodem/perturb.hpp"

namespace tomodem::cli {
namespace {

int run(Args& a) {
    const std::string in = a.positional(0, "BEADS.csv");
    const PerturbationType type = parse_perturbation_type(a.required("type"));
    const double eps = parse_number(a.required("eps-um"), "--eps-um");
    if (eps < 0) throw InvalidInput("--eps-um: must be >= 0, got " + std::to_string(eps));
    const long long seed = parse_integer(a.required("seed"), "--seed");
    if (seed < 0) throw InvalidInput("--seed: must be >= 0, got " + std::to_string(seed));
    const std::string out = a.required("out");
    a.finish(1);

    const BeadList beads = read_beads_csv(in);
    Perturbation p;
    try {
        p = perturb_beads(beads, type, eps, std::uint64_t(seed));
    } catch (const InvalidInput& e) {
        throw InvalidInput(in + ": " + e.what());
    }
    write_beads_csv(out, p.beads);
    write_file_atomic(out + ".json", format_perturbation_json(p));
    std::printf("type %s, eps %.3f um: mu %.4f um, sigma %.4f um, %zu beads, %zu redraws\n", to_string(type).c_str(),
                eps, p.mu_um, p.sigma_um, p.beads.size(), p.redraws);
    return 0;
}

const CommandRegistration reg{Command{
    "perturb", "perturb radii (type I, II) or centres (type III) as in the sensitivity analysis",
    "usage: tomodem perturb BEADS.csv --type I|II|III --eps-um E --seed N --out OUT.csv\n"
    "\n"
    "  type I    radii += N(0, E^2)\n"
    "  type II   radii += N(mu, E^2 - mu^2), mu < 0 the root in (-E, 0) of the paper's\n"
    "            zero-volume-change cubic -2mu^3 + 3(<r^2> + E^2)mu + 3<r>E^2 = 0\n"
    "  type III  centres += N(0, E^2/3 I)\n"
    "\n"
    "A perturbed radius below 10% of the original is drawn again. Each bead's draw depends\n"
    "only on the seed and its id. Writes OUT.csv (ids and status kept) and OUT.csv.json\n"
    "(type, eps, seed, mu, sigma, moments, redraws).\n",
    run}};

}  // namespace
}  // namespace tomodem::cli
