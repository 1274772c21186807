// Splash blobs fitted beside a bead's edge (refine.cpp): a splash is taken
// for the Gaussian blob a exp(-|x - c|^2 / (2 s^2)) it is in the scan, added
// to whatever lies under it. Fitted to the residual the bead's model leaves
// on its shell samples, the blob can be taken out of those samples instead
// of leaving them out (the splash mask), which under a wide splash left too
// little edge to fit: `small`'s bead 146, its shell 90 % masked.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "tomodem/preprocess.hpp"

namespace tomodem {

struct BlobFit {
    double c[3] = {0, 0, 0};  // um
    double a = 0, s = 1;      // gray, um
    SplashBlob origin;        // the splash mask's estimate it started from (its bounds and prior)
    // How far out the blob still adds `gray` (0 when it adds less anywhere).
    double radius_at(double gray) const;
    double reach_um() const { return radius_at(1.0); }
};

// A fit that starts at splash sb.
BlobFit blob_start(const SplashBlob& sb);

// The blobs of `splashes` whose 1-gray reach crosses the shell of half-width
// w um about the sphere (centre c, radius R), as fits to start from.
std::vector<BlobFit> blobs_near(const std::vector<SplashBlob>& splashes, const double c[3], double R, double w);

// The share of the sphere (centre c, radius R) that the blobs' 2-gray balls
// cover, as the mask would (summed over the blobs, each at most 1).
double shell_share(const std::vector<BlobFit>& blobs, const double c[3], double R);

// Adds sign x the blobs' values at the n samples (x, y, z) to out.
void add_blob_values(const std::vector<BlobFit>& blobs, const double* x, const double* y, const double* z,
                     std::size_t n, double sign, double* out);

// The samples (indices into x, y, z) within reach of the blobs (their 1-gray
// radius and a width more: the fit may move or widen them), every k-th of
// them so that about a thousand a blob are left (five parameters a blob
// need no more).
std::vector<std::uint32_t> samples_near_blobs(const std::vector<BlobFit>& blobs, const double* x, const double* y,
                                              const double* z, std::size_t n);

// Fits the blobs (jointly, Huber-weighted Levenberg-Marquardt on centre,
// amplitude and width) to residual e at the q samples (x, y, z) near them.
// The fit holds a prior on each blob's centre (sd the origin's width) and
// width (sd half of it). A blob whose fit leaves the bounds that make it
// the splash of its origin (amplitude within a factor 8 of the origin's,
// width between a third of a voxel and three times the origin's, centre
// within two of its widths and a voxel of the origin's) keeps its start.
// Returns whether every blob was fitted so (false, the blobs unchanged,
// with fewer than 30 samples a blob, or when no step lowered the cost).
bool fit_blobs(std::vector<BlobFit>& blobs, const double* x, const double* y, const double* z, const double* e,
               std::size_t q, double voxel_um);

}  // namespace tomodem
