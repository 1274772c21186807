// The detection chain as one call, and its report; see tomodem/segment.hpp.
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <cmath>
#include <fstream>
#include <functional>
#include <numbers>
#include <sstream>
#include <string>
#include <unordered_map>

#include "tomodem/bead_edit.hpp"
#include "tomodem/distance.hpp"
#include "tomodem/segment.hpp"
#include "tomodem/resources.hpp"
#include "wall_cut.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace tomodem {

double peak_rss_mb() {
    std::ifstream f("/proc/self/status");
    std::string line;
    while (std::getline(f, line)) {
        if (line.rfind("VmHWM:", 0) == 0) {
            std::istringstream s(line.substr(6));
            double kb = 0;
            s >> kb;
            return kb / 1024.0;
        }
    }
    return 0.0;
}

namespace {

using Clock = std::chrono::steady_clock;

struct Source {
    Dims dims;
    Spacing spacing;
    // The gray image block-averaged by K, spacing set.
    std::function<Volume<float>(int)> detection_volume;
    // Refinement at full resolution; `detection` is the K = 1 image when it exists.
    std::function<RefineReport(BeadList&, const RefineOptions&, const Volume<float>*, const Progress&)> refine;
    // Full-resolution voxels [lo, hi] (inclusive, clipped to the image).
    std::function<GrayBlock(std::array<std::ptrdiff_t, 3>, std::array<std::ptrdiff_t, 3>)> block;
};

// Beads flagged aspherical by their refined fit (those at `flagged`) take the
// centroid and volume-equivalent radius of their glass (glass_volume) on a
// full-resolution block, the container's glass (the wall, the plate below
// and the hole tube, within four blur widths and a voxel) left out; a bead
// whose glass reaches there keeps its fit, as does one the image border
// cuts or whose measurement is off the fit by more than a fifth of its
// radius in centre or radius.
// Returns how many were taken.
std::size_t size_aspherical_beads(BeadList& beads, const std::vector<std::size_t>& flagged,
                                  const std::vector<EdgeLevels>& edges, const Source& src,
                                  const std::optional<Container>& container, const RingLookup& rings,
                                  const std::function<double(double)>& drift) {
    std::size_t taken = 0;
    const Spacing sp = src.spacing;
    for (std::size_t b : flagged) {
        const Bead& t = beads[b];
        // An ellipsoid of the paper's aspect (up to 1.3) reaches 1.3 fitted radii.
        const double reach = 1.35 * t.radius_um + 4.0 * edges[b].blur_um;
        // The container's glass (the wall, the plate and the hole tube, as
        // the refinement cuts them, with the edge's margin) is left out.
        std::function<bool(double, double, double)> cut;
        if (container) {
            const WallCut wall(*container, 4.0 * edges[b].blur_um + std::min({sp.x, sp.y, sp.z}), true);
            cut = [wall](double x, double y, double z) { return wall.excluded(x, y, z); };
        }
        BeadList nbrs;
        std::vector<EdgeLevels> nbr_edges;
        for (std::size_t o = 0; o < beads.size(); ++o) {
            if (o == b || !(edges[o].interior > edges[o].exterior)) continue;
            if (std::hypot(beads[o].centre_um[0] - t.centre_um[0], beads[o].centre_um[1] - t.centre_um[1],
                           beads[o].centre_um[2] - t.centre_um[2]) < reach + beads[o].radius_um + 5.0 * edges[o].blur_um)
                nbrs.push_back(beads[o]), nbr_edges.push_back(edges[o]);
        }
        // The bead's own levels are the misfit sphere's (on the paper size's
        // ellipsoids 3-11 gray of contrast for the scanner's 15, the air
        // level 8 gray high): its neighbours' median levels and blur, fitted
        // where a sphere fits (and at its height, under the z drift).
        if (nbrs.size() < 3) continue;
        auto median = [&](double EdgeLevels::*field) {
            std::vector<double> v;
            for (const EdgeLevels& n : nbr_edges) v.push_back(n.*field);
            std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
            return v[v.size() / 2];
        };
        // Each neighbour's levels brought to the bead's height, and the block's
        // gray values to it slice by slice, along the z drift (the per-slice
        // threshold's): over the 600 um of a paper-size bead it moved one
        // ellipsoid's centroid 1.6 um up.
        for (std::size_t n = 0; n < nbrs.size(); ++n) {
            const double d = drift(nbrs[n].centre_um[2]) - drift(t.centre_um[2]);
            nbr_edges[n].interior -= d, nbr_edges[n].exterior -= d;
        }
        const EdgeLevels e{median(&EdgeLevels::interior), median(&EdgeLevels::exterior), median(&EdgeLevels::blur_um)};
        std::array<std::ptrdiff_t, 3> lo, hi;
        const double step[3] = {sp.x, sp.y, sp.z};
        for (int k = 0; k < 3; ++k) {
            lo[k] = static_cast<std::ptrdiff_t>(std::floor((t.centre_um[k] - reach) / step[k]));
            hi[k] = static_cast<std::ptrdiff_t>(std::ceil((t.centre_um[k] + reach) / step[k]));
        }
        // A bead the image border cuts keeps its fit: its moments would be a part's.
        const std::size_t n[3] = {src.dims.nx, src.dims.ny, src.dims.nz};
        if (lo[0] < 0 || lo[1] < 0 || lo[2] < 0 || hi[0] >= std::ptrdiff_t(n[0]) || hi[1] >= std::ptrdiff_t(n[1]) ||
            hi[2] >= std::ptrdiff_t(n[2]))
            continue;
        GrayBlock g = src.block(lo, hi);
        for (std::size_t k = 0; k < g.gray.nz(); ++k) {
            const auto d = static_cast<float>(drift((double(g.origin[2] + k) + 0.5) * sp.z) - drift(t.centre_um[2]));
            for (std::size_t j = 0; j < g.gray.ny(); ++j)
                for (std::size_t i = 0; i < g.gray.nx(); ++i)  // and the refinement's ring correction
                    g.gray(i, j, k) -= d + (rings.empty() ? 0.0f : rings.at(g.origin[0] + i, g.origin[1] + j, g.origin[2] + k));
        }
        const GlassVolume v = glass_volume(g.gray, g.origin, t, e, reach, nbrs, nbr_edges, cut);
        const double moved = std::hypot(v.centroid_um[0] - t.centre_um[0], v.centroid_um[1] - t.centre_um[1],
                                        v.centroid_um[2] - t.centre_um[2]);
        if (!(v.volume_um3 > 0) || std::abs(v.radius_um - t.radius_um) > 0.2 * t.radius_um || moved > 0.2 * t.radius_um)
            continue;
        beads[b].centre_um = v.centroid_um;
        beads[b].radius_um = v.radius_um;
        ++taken;
    }
    return taken;
}

class StageClock {
public:
    explicit StageClock(SegmentReport& r) : rep_(r), t0_(Clock::now()), last_(t0_) {}
    void done(const std::string& name) {
        const auto now = Clock::now();
        rep_.stages.push_back({name, std::chrono::duration<double>(now - last_).count(), peak_rss_mb()});
        last_ = now;
        rep_.wall_s = std::chrono::duration<double>(now - t0_).count();
        rep_.peak_rss_mb = peak_rss_mb();
    }

private:
    SegmentReport& rep_;
    Clock::time_point t0_, last_;
};

Spacing spacing_from(const std::optional<std::array<double, 3>>& v) {
    const auto& a = *v;
    for (double x : a)
        if (!(x > 0) || !std::isfinite(x)) throw InvalidInput("--voxel-um: voxel sizes must be positive and finite");
    return Spacing{a[0], a[1], a[2]};
}

int auto_downsample(const Dims& d, double max_voxels) {
    int k = 1;
    while (double(d.count()) / (double(k) * k * k) > max_voxels && k < 16) k *= 2;
    return k;
}

// Detection at 1/K holds the gray copy, the binary, the distance map and the
// labels of the detection grid (about 13 bytes a voxel); at K = 1 the gray
// image stays for the refinement as well.
std::uint64_t detection_bytes(const Dims& d, int K) {
    const std::uint64_t v = std::uint64_t((d.nx + K - 1) / K) * ((d.ny + K - 1) / K) * ((d.nz + K - 1) / K);
    return v * 13;
}

SegmentResult run(const Source& src, const SegmentOptions& opt, const Progress& progress) {
    SegmentResult res;
    SegmentReport& rep = res.report;
    rep.dims = src.dims;
    rep.spacing = src.spacing;
    const Dims d = src.dims;
    if (d.nx < 3 || d.ny < 3 || d.nz < 3) {
        throw InvalidInput("segment: the image is " + std::to_string(d.nx) + " x " + std::to_string(d.ny) + " x " +
                           std::to_string(d.nz) + " voxels; 3D bead detection needs at least 3 columns, rows and slices");
    }
#ifdef _OPENMP
    if (opt.threads > 0) omp_set_num_threads(opt.threads);
#endif
    if (opt.downsample < 0 || opt.downsample > 16) {
        throw InvalidInput("--downsample: must be 1..16 (0: automatic), got " + std::to_string(opt.downsample));
    }
    rep.downsample = opt.downsample > 0 ? opt.downsample : auto_downsample(d, opt.auto_max_voxels);
    int K = rep.downsample;
    StageClock clock(rep);

    Volume<float> gray;
    PreprocessResult pre;
    auto read_and_preprocess = [&](int k) {
        gray = Volume<float>();
        pre = PreprocessResult();
        gray = src.detection_volume(k);
        rep.detection_dims = gray.dims();
        if (gray.nx() < 3 || gray.ny() < 3 || gray.nz() < 3) {
            throw InvalidInput("--downsample " + std::to_string(k) + " leaves fewer than 3 voxels along an axis");
        }
        clock.done(k > 1 ? "read_downsample" : "read");
        progress.report(0.05);
        PreprocessOptions po = opt.preprocess;
        po.block_mean = k;
        // Rings and the splash mask serve the refinement only.
        po.measure_rings = opt.preprocess.measure_rings || (opt.refine && opt.ring_correction);
        po.splash_mask = opt.preprocess.splash_mask && opt.refine;
        po.keep_bright_glass = opt.refine && opt.recover_missed;
        pre = preprocess(gray, po, progress.sub(0.05, 0.3, "preprocess"));
        rep.preprocess = pre.report;
        clock.done("preprocess");
    };
    read_and_preprocess(K);
    const double full_vox = std::min({src.spacing.x, src.spacing.y, src.spacing.z});
    auto radius_vox_at = [&](int k) { return pre.report.bead_radius_um / (full_vox * k); };
    // Detection loses beads below about 8 voxels of radius (medium at 1/2
    // scale, 5 voxels: 99.2-99.3 % found, against 99.9 % at 10 voxels; 87-89 %
    // before the block-mean smoothing rule of preprocess): the automatic
    // scale goes finer, as far as the memory allows, and a coarse scale that
    // stays is reported as a warning.
    if (opt.downsample == 0 && K > 1 && pre.report.glass_voxels > 0 && radius_vox_at(K) < opt.min_detection_radius_vox) {
        int k = K;
        const std::uint64_t avail = available_memory_bytes();
        while (k > 1 && radius_vox_at(k) < opt.min_detection_radius_vox && detection_bytes(d, k / 2) <= avail) k /= 2;
        if (k != K) {
            std::ostringstream n;
            n.precision(3);
            n << "automatic downsample " << K << " -> " << k << ": bead radius " << radius_vox_at(K) << " voxels at 1/" << K
              << " scale is below " << opt.min_detection_radius_vox << " voxels";
            rep.notes.push_back(n.str());
            K = rep.downsample = k;
            read_and_preprocess(K);
        }
    }
    rep.detection_radius_vox = radius_vox_at(K);
    if (pre.report.glass_voxels > 0 && rep.detection_radius_vox < opt.min_detection_radius_vox) {
        std::ostringstream w;
        w.precision(3);
        w << "bead radius " << rep.detection_radius_vox << " voxels at the detection scale (1/" << K << ") is below "
          << opt.min_detection_radius_vox << " voxels: expect missed and fused beads (about 99 % found at 5 voxels, 99.9 % at 10)";
        if (K > 1) w << "; --downsample " << std::max(1, K / 2) << " detects at a finer scale";
        rep.warnings.push_back(w.str());
    }
    // The K = 1 gray image stays for the refinement; a downsampled one may
    // start it (RefineOptions::coarse, SegmentOptions::coarse_start). On
    // `medium` at 1/2 (beads of 4.7 voxels there) the round took the
    // refinement from 3.4 to 2.3 s, centre RMS 1.67 -> 1.60 um; at the paper's
    // size at 1/4 (17 voxels) it saved little (refinement 15.0 -> 16.1 s
    // when introduced; 13.1-13.7 -> 12.0-12.8 s at ecb303a) for 0.26 GB more
    // peak memory (1.0 -> 1.3 GB).
    Volume<float> coarse_gray;
    const bool coarse_start = opt.coarse_start > 0 ||
                              (opt.coarse_start < 0 && radius_vox_at(K) < opt.min_detection_radius_vox);
    if (K > 1 && opt.refine && coarse_start) coarse_gray = std::move(gray);
    if (K > 1 || !opt.refine) gray = Volume<float>();

    const auto glass = pre.report.glass_voxels;
    if (glass == 0) {
        rep.notes.push_back("no glass found: no beads");
        clock.done("done");
        return res;
    }
    if (glass == pre.binary.size() || !has_background(pre.binary)) {
        throw InvalidInput("segment: every voxel is glass after thresholding (all-glass image or threshold " +
                           std::to_string(pre.report.threshold_per_slice.empty() ? 0.0 : pre.report.threshold_per_slice[0]) +
                           " too low): no air separates beads");
    }
    const Spacing det_sp = pre.binary.spacing();
    Volume<float> dist = distance_map(pre.binary, progress.sub(0.3, 0.4, "distance map"));
    clock.done("distance_map");

    const double R = pre.report.bead_radius_um;
    const double vox = std::min({dist.spacing().x, dist.spacing().y, dist.spacing().z});
    if (opt.h_um >= 0) {
        rep.h_um = opt.h_um;
        rep.h_overridden = true;
    } else {
        rep.h_um = std::max(1.0 * vox, opt.h_fraction * R);
    }
    WatershedOptions wo;
    wo.h_um = rep.h_um;
    WatershedResult ws = watershed(dist, wo, progress.sub(0.4, 0.55, "watershed"));
    rep.watershed_regions = ws.count;
    rep.watershed_maxima = ws.basins_opened;
    clock.done("watershed");

    SphereFitOptions fo = opt.fit;
    fo.h_um = rep.h_um;
    SphereFitResult fit = fit_spheres(ws.labels, dist, fo, progress.sub(0.55, 0.65, "fit spheres"));
    rep.fit = fit.report;
    clock.done("fit_spheres");
    res.beads = std::move(fit.beads);

    // The binary stays until the recovery of missed beads has read it.
    if (opt.keep_stages) {
        res.binary = std::move(pre.binary);
        res.distance = std::move(dist);
        res.labels = std::move(ws.labels);
    } else {
        dist = Volume<float>();
        ws.labels = LabelVolume();
    }
    const Volume<uint8_t>& binary = opt.keep_stages ? res.binary : pre.binary;

    RefineOptions ro = opt.refine_options;
    if (opt.refine && !res.beads.empty()) {
        ro.detection_voxel_um = vox;
        ro.threads = opt.threads;
        if (!ro.container) {
            if (opt.preprocess.container) {
                ro.container = opt.preprocess.container;
                ro.plate_known = true;
            } else if (pre.report.wall.found) {
                ro.container = wall_to_container(pre.report.wall, det_sp, rep.detection_dims.nz);
                ro.fit_plate = true;
            }
        }
        if (ro.initial_sigma_um < 0) ro.initial_sigma_um = 1.2 * std::min({src.spacing.x, src.spacing.y, src.spacing.z});
        if (!ro.excluded && pre.splash_mask.size()) {
            ro.excluded = &pre.splash_mask;
            if (!ro.splashes && !pre.splash_blobs.empty()) ro.splashes = &pre.splash_blobs;
        }
        if (!ro.rings && !pre.rings.offset.empty()) {
            ro.rings = &pre.rings;
            rep.ring_max_gray = pre.rings.max_abs();
        }
        if (coarse_gray.size()) ro.coarse = &coarse_gray;
        rep.refine = src.refine(res.beads, ro, gray.size() ? &gray : nullptr, progress.sub(0.65, 0.95, "refine"));
        rep.refined = true;
        clock.done("refine");
    }
    // Bead ids are still the fit's labels here (1..n).
    const std::size_t fitted = res.beads.size();
    if (rep.refined && opt.recover_missed) {
        // The fits the overlap rule drops anyway go before the recovery: held
        // as neighbours they would bend a candidate's fit and bar it (`medium`
        // at 1/2: a piece of bead 71 over bead 44, which refined to 243 um
        // for its 315 um and overlapped the piece).
        rep.overlap_dropped += drop_overlapping_beads(res.beads, opt.max_overlap, &rep.refine);
        rep.recovered = recover_missed(
            res.beads, rep.refine, binary, rep.fit.reference_radius_um, opt.max_overlap, ro,
            [&](BeadList& beads, const RefineOptions& o) {
                return src.refine(beads, o, gray.size() ? &gray : nullptr, progress.sub(0.95, 1.0, "recover"));
            },
            &pre.bright_glass, &rep.replaced_oversized);
        clock.done("recover_missed");
    }
    coarse_gray = Volume<float>();
    pre.bright_glass = Volume<uint8_t>();
    // Each bead's fitted edge by id (drop_splashes below reorders the list).
    std::unordered_map<std::int64_t, EdgeLevels> edge_of;
    if (rep.refined)
        for (std::size_t b = 0; b < res.beads.size() && b < rep.refine.interior_level.size(); ++b)
            if (std::isfinite(rep.refine.interior_level[b]))
                edge_of[res.beads[b].id] = {rep.refine.interior_level[b], rep.refine.exterior_level[b], rep.refine.blur_um[b]};
    if (opt.keep_stages) res.splash_mask = std::move(pre.splash_mask);
    else pre.binary = Volume<uint8_t>();
    if (rep.refined) {
        rep.splashes_dropped = drop_splashes(res.beads, rep.refine, pre.report.levels.glass_level,
                                             pre.report.levels.void_level, &pre.splash_blobs);
    }
    if (rep.refined) {
        std::vector<uint8_t> was_auto(res.beads.size());
        for (std::size_t b = 0; b < res.beads.size(); ++b) was_auto[b] = res.beads[b].status == BeadStatus::Auto;
        rep.aspherical_fits = flag_aspherical_fits(res.beads, full_vox);
        std::vector<std::size_t> flagged;
        for (std::size_t b = 0; b < res.beads.size(); ++b)
            if (was_auto[b] && res.beads[b].status == BeadStatus::Flagged) flagged.push_back(b);
        if (!flagged.empty() && src.block) {
            std::vector<EdgeLevels> edges(res.beads.size());
            for (std::size_t b = 0; b < res.beads.size(); ++b) {
                const auto it = edge_of.find(res.beads[b].id);
                if (it != edge_of.end()) edges[b] = it->second;
            }
            const RingLookup rings = ro.rings ? RingLookup(*ro.rings, src.dims, src.spacing) : RingLookup();
            // The z drift: the per-slice threshold of the detection, by height.
            const std::vector<double>& thr = pre.report.threshold_per_slice;
            const double det_z = rep.detection_dims.nz ? src.spacing.z * double(src.dims.nz) / double(rep.detection_dims.nz) : 0;
            auto drift = [&](double z_um) {
                if (thr.empty() || !(det_z > 0)) return 0.0;
                const double k = std::clamp(z_um / det_z - 0.5, 0.0, double(thr.size() - 1));
                const auto k0 = static_cast<std::size_t>(k);
                const std::size_t k1 = std::min(k0 + 1, thr.size() - 1);
                const double v = thr[k0] + (k - double(k0)) * (thr[k1] - thr[k0]);
                return std::isfinite(v) ? v : 0.0;
            };
            rep.aspherical_sized = size_aspherical_beads(res.beads, flagged, edges, src,
                                                         rep.refine.plate_cut ? rep.refine.container : std::nullopt, rings,
                                                         drift);
            clock.done("aspherical_volume");
        }
    }
    rep.plate_dropped = drop_beads_in_plate(res.beads, pre.report, det_sp);
    rep.overlap_dropped += drop_overlapping_beads(res.beads, opt.max_overlap);
    if ((rep.overlap_dropped || rep.splashes_dropped || rep.plate_dropped) && res.labels.size()) {
        std::vector<std::uint32_t> to(fitted + 1, 0);
        for (std::size_t b = 0; b < res.beads.size(); ++b)
            if (res.beads[b].id >= 1 && std::size_t(res.beads[b].id) <= fitted) to[res.beads[b].id] = std::uint32_t(b + 1);
        for (auto& v : res.labels.values()) v = v <= fitted ? to[v] : 0;
    }
    for (std::size_t b = 0; b < res.beads.size(); ++b) res.beads[b].id = static_cast<std::int64_t>(b + 1);
    rep.beads = res.beads.size();
    progress.report(1.0);
    return res;
}

}  // namespace

// A fit centred in the plate's body is a piece of the plate that the
// bright exclusion left inside where the plate is barely brighter than its
// level (`small` seed 4: the plate's blurred underside, 6 false beads).
std::size_t drop_beads_in_plate(BeadList& beads, const PreprocessReport& pre, const Spacing& det) {
    if (pre.plate_slice_end < pre.plate_slice_begin + 3 || !pre.wall.found) return 0;
    const std::size_t n = beads.size();
    std::erase_if(beads, [&](const Bead& b) {
        const double k = b.centre_um[2] / det.z - 0.5;
        if (!(k > double(pre.plate_slice_begin) + 1 && k < double(pre.plate_slice_end) - 1)) return false;
        const double dx = b.centre_um[0] - pre.wall.cx(k) * det.x, dy = b.centre_um[1] - pre.wall.cy(k) * det.y;
        return std::hypot(dx, dy) > pre.plate_hole_radius_um;
    });
    return n - beads.size();
}

SegmentResult segment_file(const std::string& path, const SegmentOptions& opt, const Progress& progress) {
    auto reader = std::make_shared<TiffSlabReader>(path);
    const TiffStackInfo info = reader->info();
    Source src;
    src.dims = info.dims;
    std::string spacing_source;
    if (opt.voxel_um) {
        src.spacing = spacing_from(opt.voxel_um);
        spacing_source = "option";
    } else if (info.has_calibration) {
        src.spacing = info.spacing;
        spacing_source = "tiff";
    } else {
        throw InvalidInput(path + ": the TIFF has no voxel size calibration; give it with --voxel-um S (or SX,SY,SZ)");
    }
    const Spacing sp = src.spacing;
    src.detection_volume = [reader, sp, &progress, path](int K) {
        const Dims d = reader->info().dims;
        // Detection holds the gray copy, the binary image, the distance map and
        // the labels of the detection grid: about 13 bytes a voxel.
        const std::uint64_t voxels = checked_product({(d.nx + K - 1) / K, (d.ny + K - 1) / K, (d.nz + K - 1) / K}, "segment: " + path);
        check_memory(voxels * 13, "segment: detection at 1/" + std::to_string(K) + " scale of " + path,
                     "--downsample " + std::to_string(2 * K) + " needs an eighth of it");
        if (K == 1) {
            Volume<float> v = reader->read_slab<float>(0, d.nz);
            v.set_spacing(sp);
            return v;
        }
        const Dims o{(d.nx + K - 1) / K, (d.ny + K - 1) / K, (d.nz + K - 1) / K};
        Volume<float> out(o, Spacing{sp.x * K, sp.y * K, sp.z * K});
        // Blocks of K slices read in the file's own voxel type (the block
        // mean sums them as doubles: the same sums as of their float copies,
        // without writing 4 bytes a voxel first) into one slab buffer for the
        // whole stack (a fresh one per block, 40 MB at the paper's size, cost
        // 20 s of page faults).
        auto read_all = [&](auto type_tag) {
            using T = decltype(type_tag);
            Volume<T> slab;
            for (std::size_t kk = 0; kk < o.nz; ++kk) {
                const std::size_t k0 = kk * K, n = std::min<std::size_t>(K, d.nz - k0);
                reader->read_slab<T>(k0, n, slab);
                slab.set_spacing(sp);
                Volume<float> ds = downsample_mean(slab, K);
                std::copy(ds.slice(0), ds.slice(0) + o.slice(), out.slice(kk));
                if ((kk & 15) == 0) progress.sub(0.0, 0.05, "read").report(double(kk) / double(o.nz));
            }
        };
        switch (reader->info().type) {
            case VoxelType::U8: read_all(std::uint8_t{}); break;
            case VoxelType::U16: read_all(std::uint16_t{}); break;
            case VoxelType::F32: read_all(float{}); break;
        }
        return out;
    };
    src.refine = [reader, sp](BeadList& beads, const RefineOptions& ro, const Volume<float>* full, const Progress& p) {
        if (full) return refine_beads(*full, beads, ro, p);
        return refine_beads_from_tiff(*reader, sp, beads, ro, p);
    };
    src.block = [reader, sp](std::array<std::ptrdiff_t, 3> lo, std::array<std::ptrdiff_t, 3> hi) {
        return read_gray_block(*reader, sp, lo, hi);
    };
    SegmentResult r = run(src, opt, progress);
    r.report.input = path;
    r.report.spacing_source = spacing_source;
    return r;
}

template <class T>
SegmentResult segment_volume(const Volume<T>& gray, const SegmentOptions& opt, const Progress& progress) {
    Source src;
    src.dims = gray.dims();
    src.spacing = opt.voxel_um ? spacing_from(opt.voxel_um) : gray.spacing();
    const Spacing sp = src.spacing;
    src.detection_volume = [&gray, sp](int K) {
        Volume<float> v = downsample_mean(gray, K);
        v.set_spacing(Spacing{sp.x * K, sp.y * K, sp.z * K});
        return v;
    };
    src.refine = [&gray, sp](BeadList& beads, const RefineOptions& ro, const Volume<float>* full, const Progress& p) {
        if (full) return refine_beads(*full, beads, ro, p);
        if (gray.spacing() == sp) return refine_beads(gray, beads, ro, p);
        Volume<T> g = gray;
        g.set_spacing(sp);
        return refine_beads(g, beads, ro, p);
    };
    src.block = [&gray, sp](std::array<std::ptrdiff_t, 3> lo, std::array<std::ptrdiff_t, 3> hi) {
        GrayBlock g = crop_gray_block(gray, lo, hi);
        g.gray.set_spacing(sp);
        return g;
    };
    SegmentResult r = run(src, opt, progress);
    r.report.input = "(memory)";
    r.report.spacing_source = opt.voxel_um ? "option" : "volume";
    return r;
}

template SegmentResult segment_volume(const Volume<uint8_t>&, const SegmentOptions&, const Progress&);
template SegmentResult segment_volume(const Volume<uint16_t>&, const SegmentOptions&, const Progress&);
template SegmentResult segment_volume(const Volume<float>&, const SegmentOptions&, const Progress&);

void write_labels_tiff(const std::string& path, const LabelVolume& labels) {
    std::uint32_t mx = 0;
    for (std::uint32_t v : labels.values()) mx = std::max(mx, v);
    if (mx <= 65535) {
        Volume<uint16_t> v(labels.dims(), labels.spacing());
        std::transform(labels.values().begin(), labels.values().end(), v.values().begin(),
                       [](std::uint32_t x) { return static_cast<uint16_t>(x); });
        write_tiff(path, v);
        return;
    }
    if (mx > (1u << 24)) {
        throw ResourceLimit(path + ": " + std::to_string(mx) + " labels exceed 2^24, the exact range of a 32-bit float TIFF");
    }
    Volume<float> v(labels.dims(), labels.spacing());
    std::transform(labels.values().begin(), labels.values().end(), v.values().begin(),
                   [](std::uint32_t x) { return static_cast<float>(x); });
    write_tiff(path, v);
}

LabelVolume read_labels_tiff(const std::string& path) {
    const AnyVolume any = read_tiff(path);
    return std::visit(
        [&](const auto& v) {
            LabelVolume L(v.dims(), v.spacing());
            for (std::size_t p = 0; p < v.size(); ++p) {
                const double x = static_cast<double>(v.data()[p]);
                if (!(x >= 0) || x != std::floor(x) || x > double(1u << 24)) {
                    throw InvalidInput(path + ": voxel " + std::to_string(p) + " holds " + std::to_string(x) +
                                       ", not a label (a non-negative integer)");
                }
                L.data()[p] = static_cast<std::uint32_t>(x);
            }
            return L;
        },
        any);
}

void write_segment_stages(const std::string& dir, const SegmentResult& r) {
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) throw IoError(dir + ": cannot create the folder: " + ec.message());
    if (r.binary.size()) write_tiff(dir + "/binary.tif", r.binary);
    if (r.distance.size()) write_tiff(dir + "/distance.tif", r.distance);
    if (r.labels.size()) write_labels_tiff(dir + "/labels.tif", r.labels);
    if (r.splash_mask.size()) write_tiff(dir + "/splash_mask.tif", r.splash_mask);
}

nlohmann::json to_json(const PreprocessReport& r) {
    using nlohmann::json;
    json j;
    j["noise_sigma_gray"] = r.noise_sigma;
    j["denoise"] = to_string(r.denoise);
    j["denoise_sigma_um"] = r.sigma_um;
    j["void_level_gray"] = r.levels.void_level;
    j["glass_level_gray"] = r.levels.glass_level;
    j["threshold_gray"] = r.levels.threshold;
    j["phase_separation"] = r.levels.separation;
    j["two_phases"] = r.levels.bimodal;
    j["glass_fraction"] = r.levels.glass_fraction;
    j["threshold_layer_um"] = r.layer_um;
    j["threshold_overridden"] = r.threshold_overridden;
    if (!r.threshold_per_slice.empty()) {
        const auto [lo, hi] = std::minmax_element(r.threshold_per_slice.begin(), r.threshold_per_slice.end());
        j["threshold_min_gray"] = std::isfinite(*lo) ? json(*lo) : json(nullptr);
        j["threshold_max_gray"] = std::isfinite(*hi) ? json(*hi) : json(nullptr);
    }
    j["container_given"] = r.container_given;
    j["wall_found"] = r.wall.found;
    if (r.wall.found) {
        j["wall"] = {{"centre_slice0_vox", {r.wall.cx0, r.wall.cy0}},
                     {"drift_vox_per_slice", {r.wall.dcx_dk, r.wall.dcy_dk}},
                     {"inner_radius_vox", r.wall.inner_radius_vox},
                     {"wall_level_gray", r.wall.wall_level},
                     {"rms_vox", r.wall.rms_vox}};
    }
    j["wall_margin_um"] = r.wall_margin_um;
    j["bright_exclusion_level_gray"] = r.bright_level;
    if (r.plate_slice_end > r.plate_slice_begin) {
        j["plate_slices"] = {r.plate_slice_begin, r.plate_slice_end};
        j["plate_hole_radius_um"] = r.plate_hole_radius_um;
    }
    j["residual_noise_gray"] = r.residual_noise;
    j["bead_radius_um"] = r.bead_radius_um;
    j["bead_radius_overridden"] = r.bead_radius_overridden;
    j["opened_voxels"] = r.opened_voxels;
    j["splashes_removed"] = r.splashes_removed;
    j["splash_voxels"] = r.splash_voxels;
    j["splash_mask_level_gray"] = r.splash_mask_level;
    j["splashes_masked"] = r.splashes_masked;
    j["splash_mask_voxels"] = r.splash_mask_voxels;
    j["bubbles_filled"] = r.bubbles_filled;
    j["bubble_voxels"] = r.bubble_voxels;
    j["inside_voxels"] = r.inside_voxels;
    j["glass_voxels"] = r.glass_voxels;
    j["notes"] = r.notes;
    return j;
}

nlohmann::json to_json(const SphereFitReport& r) {
    return {{"regions", r.regions},           {"beads", r.beads},
            {"merged", r.merged},             {"split", r.split},             {"trimmed", r.trimmed},
            {"flagged", r.flagged},           {"dropped", r.dropped},
            {"flagged_border", r.border},     {"flagged_under_segmented", r.under_segmented},
            {"flagged_bad_cut", r.bad_cut},   {"flagged_aspherical", r.aspherical},
            {"reference_volume_um3", r.reference_volume_um3}, {"reference_radius_um", r.reference_radius_um}};
}

nlohmann::json to_json(const RefineReport& r) {
    return {{"refined", r.refined},           {"failed", r.failed},
            {"mean_shift_um", r.mean_shift_um}, {"mean_radius_change_um", r.mean_dr_um},
            {"mean_edge_sigma_um", r.mean_sigma_um}, {"mean_fringe_relative", r.mean_fringe},
            {"mean_contrast_gray", r.mean_contrast}, {"slabs_read", r.slabs_read},
            {"coarse_kept", r.coarse_kept},           {"plate_cut", r.plate_cut},
            {"beside_splashes", r.beside_splashes}};
}

nlohmann::json to_json(const SegmentReport& r) {
    using nlohmann::json;
    json j;
    j["input"] = r.input;
    j["dims"] = {r.dims.nx, r.dims.ny, r.dims.nz};
    j["voxel_um"] = {r.spacing.x, r.spacing.y, r.spacing.z};
    j["voxel_source"] = r.spacing_source;
    j["downsample"] = r.downsample;
    j["detection_dims"] = {r.detection_dims.nx, r.detection_dims.ny, r.detection_dims.nz};
    j["estimates"] = to_json(r.preprocess);
    j["estimates"]["watershed_h_um"] = r.h_um;
    j["estimates"]["watershed_h_overridden"] = r.h_overridden;
    j["watershed"] = {{"regions", r.watershed_regions}, {"maxima", r.watershed_maxima}};
    j["counts"] = to_json(r.fit);
    j["counts"]["found"] = r.beads;
    j["counts"]["dropped_overlapping"] = r.overlap_dropped;
    j["counts"]["recovered"] = r.recovered;
    j["counts"]["replaced_oversized"] = r.replaced_oversized;
    j["counts"]["flagged_aspherical_fit"] = r.aspherical_fits;
    j["counts"]["aspherical_sized_by_volume"] = r.aspherical_sized;
    j["counts"]["dropped_splashes"] = r.splashes_dropped;
    j["counts"]["dropped_in_plate"] = r.plate_dropped;
    j["refined"] = r.refined;
    if (r.refined) j["refine"] = to_json(r.refine);
    if (r.refined) j["refine"]["ring_max_gray"] = r.ring_max_gray;
    json st = json::array();
    for (const auto& s : r.stages) st.push_back({{"stage", s.name}, {"wall_s", s.wall_s}, {"peak_rss_mb", s.peak_rss_mb}});
    j["stages"] = st;
    j["wall_s"] = r.wall_s;
    j["peak_rss_mb"] = r.peak_rss_mb;
    j["detection_radius_vox"] = r.detection_radius_vox;
    j["notes"] = r.notes;
    j["warnings"] = r.warnings;
    return j;
}

}  // namespace tomodem
