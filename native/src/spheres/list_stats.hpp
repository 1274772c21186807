// What the rules that judge a fit against the rest of its list share
// (fit_spheres.cpp's drop_overlapping_beads and drop_splashes,
// recover_missed.cpp): the list's median and robust spread, and the per-bead
// levels of its refinement report kept in step when beads leave.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "tomodem/beads.hpp"
#include "tomodem/spheres.hpp"

namespace tomodem {

// The median (the upper one of an even count) of the finite values; NaN
// when there are none.
inline double median_of_finite(std::vector<double> v) {
    std::erase_if(v, [](double x) { return !std::isfinite(x); });
    if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
    std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(v.size() / 2), v.end());
    return v[v.size() / 2];
}

// The list's median radius and its robust sigma (1.4826 x the median
// absolute deviation).
struct RadiusSpread {
    double median = 0, sigma = 0;
};
inline RadiusSpread radius_spread(const BeadList& beads) {
    std::vector<double> r;
    r.reserve(beads.size());
    for (const Bead& b : beads) r.push_back(b.radius_um);
    RadiusSpread s;
    s.median = median_of_finite(r);
    for (double& v : r) v = std::abs(v - s.median);
    s.sigma = 1.4826 * median_of_finite(r);
    return s;
}

// Removes the per-bead levels of the beads with gone[b] set (a list of n
// beads before the removal), each vector of the report that holds one value
// per bead.
inline void erase_levels(RefineReport& refined, const std::vector<uint8_t>& gone) {
    const std::size_t n = gone.size();
    for (std::vector<double>* v : {&refined.interior_level, &refined.exterior_level, &refined.blur_um, &refined.fringe_gray}) {
        if (v->size() != n) continue;
        std::size_t w = 0;
        for (std::size_t b = 0; b < n; ++b)
            if (!gone[b]) (*v)[w++] = (*v)[b];
        v->resize(w);
    }
}

}  // namespace tomodem
