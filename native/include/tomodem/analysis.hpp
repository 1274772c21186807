// The analyses of Tsukahara et al., Phys. Rev. E 77, 061306 (2008), Sec. IV B
// and V, in one include: comparing two bead lists (compare.hpp) and the
// perturbations of the sensitivity analysis (perturb.hpp).
#pragma once

#include "tomodem/compare.hpp"
#include "tomodem/perturb.hpp"
