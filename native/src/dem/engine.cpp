// The DEM time loop (docs/dem.md): neighbour list with a skin; each contact's
// impulses added into its beads' sums in pair order as they are computed,
// four contacts and four beads at a time in the AVX2 kernels (same bits as
// the scalar code). Threads sum their shares of the pair list apart and a bead
// whose contacts span shares continues the first share's sum with the later
// shares' stored impulses, in the same order, so results do not depend on the
// thread count (docs/dem.md, "Performance").
#include <omp.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <numbers>
#include <sstream>
#include <thread>
#include <unordered_set>

#include "dem/bead_kernel.hpp"
#include "dem/contact_law.hpp"
#include "dem/contact_slots.hpp"
#include "dem/fused.hpp"
#include "dem/pair_kernel.hpp"
#include "dem/share_balance.hpp"
#include "dem/thread_tuner.hpp"
#include "dem/wall_kernel.hpp"
#include "dem/walls.hpp"
#include "tomodem/dem.hpp"
#include "tomodem/error.hpp"

namespace tomodem {

using namespace dem;

namespace {

// Asks for the cache line at p in exclusive state: a line another core has
// read must be taken back before this core writes it. (__builtin_prefetch's
// write hint is a plain read prefetch unless the whole build targets
// PRFCHW; PREFETCHW is in every x86-64 CPU that matters here, and a NOP
// where it is not.)
inline void prefetch_for_write(const void* p) {
#if defined(__x86_64__)
    asm volatile("prefetchw %0" : : "m"(*static_cast<const char*>(p)));
#else
    __builtin_prefetch(p, 1);
#endif
}

// One turn of a spin-wait: tells the core it waits (PAUSE), so that it
// spins slower and leaves its pipeline to a sibling thread.
inline void spin_pause() {
#if defined(__x86_64__)
    __builtin_ia32_pause();
#endif
}

}  // namespace

double tangential_restitution(const Material& m) {
    return m.tangential_restitution > 0.0 ? m.tangential_restitution : m.restitution;
}
double tangential_contact_time_s(const Material& m) {
    return m.tangential_contact_time_s > 0.0 ? m.tangential_contact_time_s : m.contact_time_s;
}

ContactCoefficients contact_coefficients(const Material& m, double m_eff) {
    const double an = -std::log(m.restitution) / m.contact_time_s, wn = std::numbers::pi / m.contact_time_s;
    const double tt = tangential_contact_time_s(m);
    const double at = -std::log(tangential_restitution(m)) / tt, wt = std::numbers::pi / tt;
    const double mt = 2.0 / 7.0 * m_eff;
    return {m_eff * (wn * wn + an * an), 2.0 * m_eff * an, mt * (wt * wt + at * at), 2.0 * mt * at};
}

namespace {

// Largest step of the explicit parts (the tangential spring-dashpot, and the
// coupling between the contacts of one bead) for a damped oscillator of decay
// a and natural frequency w: symplectic Euler with an explicit dashpot is
// stable while (w dt)^2 + 4 a dt < 4. w is raised by sqrt(12), the stiffest
// mode of a bead caged by 12 neighbours, which moves opposite to them.
double explicit_limit(double e, double t) {
    const double a = -std::log(e) / t, wd = std::numbers::pi / t;
    const double w = std::sqrt(12.0 * (wd * wd + a * a));
    return 2.0 * (std::sqrt(a * a + w * w) - a) / (w * w);
}

}  // namespace

double largest_stable_time_step(const Material& m) {
    return std::min(explicit_limit(m.restitution, m.contact_time_s),
                    explicit_limit(tangential_restitution(m), tangential_contact_time_s(m)));
}

namespace {

std::string fmt(double v) {
    std::ostringstream s;
    s.precision(6);
    s << v;
    return s.str();
}

bool finite3(const std::array<double, 3>& v) {
    return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}

bool safe_name(const std::string& s) {
    if (s.empty() || s == "final" || s == "summary" || s == "energy" || s == "snapshots") return false;
    for (char c : s) {
        if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.')) return false;
    }
    return s[0] != '.';
}

}  // namespace

void validate_scene(const Scene& scene, const SimulationOptions& options) {
    const Material& m = scene.material;
    auto need = [](bool ok, const std::string& msg) {
        if (!ok) throw InvalidInput("scene: " + msg);
    };
    need(std::isfinite(m.density_kg_m3) && m.density_kg_m3 > 0, "material.density_kg_m3 must be positive, got " + fmt(m.density_kg_m3));
    need(std::isfinite(m.restitution) && m.restitution > 0 && m.restitution <= 1,
         "material.restitution must be in (0, 1], got " + fmt(m.restitution));
    need(std::isfinite(m.contact_time_s) && m.contact_time_s > 0, "material.contact_time_s must be positive, got " + fmt(m.contact_time_s));
    need(std::isfinite(m.friction) && m.friction >= 0, "material.friction must be >= 0, got " + fmt(m.friction));
    need(m.tangential_restitution < 0 || (std::isfinite(m.tangential_restitution) && m.tangential_restitution > 0 && m.tangential_restitution <= 1),
         "material.tangential_restitution must be in (0, 1], got " + fmt(m.tangential_restitution));
    need(m.tangential_contact_time_s < 0 || (std::isfinite(m.tangential_contact_time_s) && m.tangential_contact_time_s > 0),
         "material.tangential_contact_time_s must be positive, got " + fmt(m.tangential_contact_time_s));
    need(finite3(scene.gravity_m_s2), "gravity_m_s2 must be finite");
    need(std::isfinite(scene.time_step_s) && scene.time_step_s > 0, "time_step_s must be positive, got " + fmt(scene.time_step_s));
    need(std::isfinite(scene.snapshot_every_s) && scene.snapshot_every_s >= 0, "snapshot_every_s must be >= 0");
    const double limit = largest_stable_time_step(m);
    if (scene.time_step_s > limit && !options.allow_large_time_step && !scene.allow_large_time_step) {
        throw InvalidInput("scene: time_step_s " + fmt(scene.time_step_s) + " s is above the largest stable step " +
                           fmt(limit) + " s for restitution " + fmt(m.restitution) + " and contact_time_s " +
                           fmt(m.contact_time_s) + " (set \"allow_large_time_step\": true or --allow-large-time-step to run anyway)");
    }
    need(!scene.phases.empty(), "phases must list at least one phase");
    std::unordered_set<std::string> names;
    for (std::size_t k = 0; k < scene.phases.size(); ++k) {
        const Phase& p = scene.phases[k];
        const std::string key = "phases[" + std::to_string(k) + "]";
        need(safe_name(p.name), key + ".name '" + p.name + "' must be non-empty, of letters, digits, '_', '-', '.', and not final/summary/energy/snapshots");
        need(names.insert(p.name).second, key + ".name '" + p.name + "' is used twice");
        need(std::isfinite(p.duration_s) && p.duration_s > 0, key + ".duration_s of phase '" + p.name + "' must be positive, got " + fmt(p.duration_s));
        need(p.duration_s >= 0.5 * scene.time_step_s, key + ".duration_s of phase '" + p.name + "' is shorter than one time step");
    }
    const dem::Walls walls(scene.container, "scene");
    std::unordered_set<std::int64_t> ids;
    for (const Bead& b : scene.beads) {
        const std::string who = "bead " + std::to_string(b.id);
        need(b.id > 0, who + ": id must be positive");
        need(ids.insert(b.id).second, who + ": duplicate id");
        need(finite3(b.centre_um), who + ": centre is not finite");
        need(std::isfinite(b.radius_um) && b.radius_um > 0, who + ": radius_um must be positive, got " + fmt(b.radius_um));
        need(finite3(b.velocity_um_s) && finite3(b.angular_velocity_rad_s), who + ": velocity is not finite");
        const V3 x = 1e-6 * b.centre_um;
        if (const char* why = walls.outside_reason(x)) {
            throw InvalidInput("scene: " + who + " at (" + fmt(b.centre_um[0]) + ", " + fmt(b.centre_um[1]) + ", " +
                               fmt(b.centre_um[2]) + ") um lies outside the container: its centre " + why);
        }
    }
}

namespace {

typedef double Quad __attribute__((vector_size(32), may_alias));
inline Quad& quad(V3& v) { return *reinterpret_cast<Quad*>(v.data()); }
inline const Quad& quad(const V3& v) { return *reinterpret_cast<const Quad*>(v.data()); }

class Engine {
public:
    Engine(const Scene& scene, const SimulationOptions& opt)
        : scene_(scene), opt_(opt), walls_(scene.container, "scene"),
          prop_(scene.material.restitution, scene.material.contact_time_s, scene.time_step_s),
          dt_(scene.time_step_s), g_(scene.gravity_m_s2) {
        const Material& m = scene.material;
        const std::size_t n = scene.beads.size();
        state_.resize(n);
        disp2_.assign(n, 0.0);
        mass_.resize(n);
        fixed_.assign(n, 0), alive_.assign(n, 1);
        double rsum = 0.0;
        for (std::size_t i = 0; i < n; ++i) {
            const Bead& b = scene.beads[i];
            state_[i].x = 1e-6 * b.centre_um;
            state_[i].v = 1e-6 * b.velocity_um_s;
            state_[i].w = b.angular_velocity_rad_s;
            const double r = state_[i].r = 1e-6 * b.radius_um;
            mass_[i] = m.density_kg_m3 * 4.0 / 3.0 * std::numbers::pi * r * r * r;
            state_[i].inv_m = 1.0 / mass_[i];
            state_[i].inv_I = 1.0 / (0.4 * mass_[i] * r * r);
            rsum += r;
        }
        inv_dt_ = 1.0 / dt_;
        for (std::size_t i = 0; i < n; ++i) state_[i].inv_m_dt = state_[i].inv_m / dt_;
        skin_ = opt.skin_rel * (n ? rsum / n : 1e-4);
        mu_ = m.friction;
        w0sq_ = prop_.w0_squared();
        const ContactCoefficients c = contact_coefficients(m, 1.0);
        kt_per_m_ = c.k_t, gt_per_m_ = c.gamma_t;
        threads_ = opt.threads > 0 ? opt.threads : omp_get_max_threads();
        vector_kernel_ = opt.vector_kernel && dem::pair_kernel_available();
        thread_cand_.resize(static_cast<std::size_t>(std::max(1, threads_)));
        thread_acc_.resize(thread_cand_.size());
        summed_ = std::vector<StepFlag>(thread_cand_.size());
        tuner_ = dem::ThreadTuner(threads_ > 1 && opt.tune_threads);
    }

    SimulationResult run(const Progress& progress);

private:
    bool active(int i) const { return alive_[i] && !fixed_[i]; }
    void rebuild();
    void step();
    bool pair_impulse(PairSlot& p, Impulse& out, double& max_ov) const;
    dem::PairKernelState kernel_state() const;
    // Pairs k0 .. k1-1 in index order: each pair that touches this step adds
    // its impulses to its two beads' sums in acc, in pair order; a pair k
    // with store[k] set (store may be null: none) also keeps them in
    // pair_out_[k], whose overlap_rel is -1 for a pair that does not touch.
    // Four at a time in the vector kernel where it runs, the scalar code for
    // lanes that enter or leave contact within the step.
    void pair_range(int k0, int k1, std::vector<int>& cand, double& max_ov, const dem::PairKernelState& st,
                    BeadSum* acc, const char* store);
    // Pair k by the scalar code, as pair_range does it.
    void scalar_pair(int k, BeadSum* acc, const char* store, double& max_ov);
    bool wall_impulse(WallSlot& p, Impulse& out, double& max_ov) const;
    dem::WallKernelState wall_kernel_state() const;
    // Wall contacts k0 .. k1-1 in index order, as pair_range does pairs.
    void wall_range(int k0, int k1, double& max_ov, const dem::WallKernelState& st, BeadSum* acc);
    // Wall contact k by the scalar code, as wall_range does it.
    void scalar_wall(int k, BeadSum* acc, double& max_ov);
    double max_overlap_rel(bool include_fixed_pairs) const;
    EnergySample energies() const;
    BeadList bead_list() const;
    void set_phase(const Phase& p);

    const Scene& scene_;
    const SimulationOptions& opt_;
    dem::Walls walls_;
    dem::NormalPropagator prop_;
    double dt_;
    V3 g_;
    double skin_, mu_, w0sq_, kt_per_m_, gt_per_m_;
    int threads_;
    bool vector_kernel_ = false;  // pairs, walls and beads four at a time (dem/*_kernel.hpp), same bits
    dem::ThreadTuner tuner_{false};
    bool step_on_team_ = false;  // this step runs on the thread team (the tuner's choice, or forced)
    bool shutter_ = true;

    // Position, velocity, spin, the last step's total contact impulse, and
    // the bead's constants beside them (dem/contact_slots.hpp).
    std::vector<dem::BeadState> state_;
    std::vector<double> mass_;
    double inv_dt_;
    std::vector<char> fixed_, alive_;

    std::vector<PairSlot> pairs_;
    std::vector<WallSlot> wall_pairs_;
    std::vector<Impulse> pair_out_, wall_out_;
    std::vector<BeadSum> acc_;  // per-bead sums of the one-thread path
    // Rebuild buffers, kept to avoid allocating.
    std::vector<int> live_, cell_start_, cell_beads_, cell_of_live_;
    struct CellBead {
        double x, y, z, r;
    };
    std::vector<CellBead> cell_packed_;  // cell_beads_' positions and radii, in that order
    std::vector<PairSlot> new_pairs_;
    std::vector<WallSlot> new_walls_;
    std::vector<int> free_;     // free beads present, in index order
    std::vector<int> cand_;     // pairs within reach this step (one-thread path)
    std::vector<std::vector<int>> thread_cand_;  // the same, per thread
    std::vector<std::vector<BeadSum>> thread_acc_;  // per-bead sums of each thread's share of the pairs
    std::vector<std::vector<PairSlot>> thread_pairs_;  // a rebuild's pairs, per thread's range of beads
    std::vector<int> partners_;                         // a rebuild's partners of one bead (one thread)
    std::vector<std::vector<int>> thread_partners_;     // the same, per thread of the team
    // The team's shares, by bead: thread t takes the beads [bead, bead'),
    // their pairs (as i), their wall contacts and their integration, so the
    // state a thread writes is mostly the state it reads next step (a bead
    // handed between cores every step costs a cache-line transfer each way).
    struct Share {
        int bead = 0, pair = 0, wall = 0, free = 0;  // first bead, pair, wall contact and free_ entry
        int first_remote_pair = 0;                   // the first of its pairs whose j lies in a later share
        // The share's first beads, up to the last one whose first pair lies
        // in an earlier share, have their wall contacts kept and their
        // totals gathered (prefix_own_, prefix_continued_); from gathered_end
        // on, a bead's sum is the thread's own (pairs, then wall contacts,
        // summed as the one-thread path does). Those beads' wall contacts and
        // free_ entries start at wall_summed and free_summed.
        int gathered_end = 0, wall_summed = 0, free_summed = 0;
    };
    std::vector<Share> shares_;  // nt + 1 entries; empty: to be computed after a rebuild
    dem::ShareBalancer balancer_;  // the shares' sizes, from the threads' measured work
    // Per thread, the last team step whose pairs and wall contacts it has
    // summed (its own cache line: polled by the later threads).
    struct alignas(64) StepFlag {
        std::atomic<std::int64_t> step{-1};
    };
    std::vector<StepFlag> summed_;
    std::int64_t team_step_ = 0;
    // Per share, the beads of later shares its pairs read: their state was
    // written on another core last step and is prefetched (each cache line
    // fetched from the other core costs about as much as a dozen contacts).
    std::vector<std::vector<int>> remote_beads_;
    // Per share, the free beads before gathered_end: those whose sums are
    // the thread's own (finished before the wait) and those that continue an
    // earlier share's sum (after it), each in index order.
    std::vector<std::vector<int>> prefix_own_, prefix_continued_;
    // Per bead, the share holding its first pair (-1: none). A bead whose
    // first pair lies in an earlier share than its own continues that
    // share's sum with the later terms, which their threads keep in
    // pair_out_; per pair, whether it is such a term (pair_store_).
    std::vector<int> first_share_;
    std::vector<char> pair_store_;
    void compute_shares(int nt);
    // Per bead, the contacts touching it in a fixed order (CSR): pair index,
    // negated-minus-one when the bead is j.
    std::vector<int> adj_start_, adj_;
    std::vector<int> wadj_start_, wadj_;
    bool need_rebuild_ = true;
    std::int64_t active_count_ = 0;  // free beads present, counted at rebuild
    double acc_bound_ = 1e300;       // bound on bead accelerations (m/s^2), from the last step
    double reach_ = 0.0;             // bound on how far a pair can close within a step (m)
    double step_max_overlap_ = 0.0, step_max_speed_ = 0.0, step_max_disp_ = 0.0;
    double step_min_height_ = 0.0;  // lowest free centre above the bottom plane (m), last step
    std::vector<double> disp2_;     // per bead: squared displacement since the last rebuild
    double removed_energy_ = 0.0;
};

void Engine::set_phase(const Phase& p) {
    shutter_ = p.hole == HoleState::Closed;
    for (std::size_t i = 0; i < state_.size(); ++i) {
        if (!alive_[i]) continue;
        const bool fix = shutter_ && walls_.height(state_[i].x) < 0.0;
        if (fix && !fixed_[i]) {
            removed_energy_ += 0.5 * mass_[i] * dot(state_[i].v, state_[i].v) + 0.5 / state_[i].inv_I * dot(state_[i].w, state_[i].w);
            state_[i].v = {0, 0, 0}, state_[i].w = {0, 0, 0}, state_[i].jtot = {0, 0, 0};
        }
        fixed_[i] = fix;
    }
    need_rebuild_ = true;
}

void Engine::rebuild() {
    const int n = static_cast<int>(state_.size());
    // Cell grid sized from the radii present.
    double rmax = 0.0;
    V3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
    // Buffers are members so a rebuild allocates nothing once they have grown.
    std::vector<int>& live = live_;
    live.clear();
    for (int i = 0; i < n; ++i) {
        if (!alive_[i]) continue;
        live.push_back(i);
        rmax = std::max(rmax, state_[i].r);
        for (int d = 0; d < 3; ++d) lo[d] = std::min(lo[d], state_[i].x[d]), hi[d] = std::max(hi[d], state_[i].x[d]);
    }
    std::vector<PairSlot>& np = new_pairs_;
    np.clear();
    if (!live.empty()) {
        const double cs = 2.0 * rmax + skin_;
        std::array<long, 3> dim{};
        for (int d = 0; d < 3; ++d) dim[d] = std::max(1L, static_cast<long>((hi[d] - lo[d]) / cs) + 1);
        const long ncell = dim[0] * dim[1] * dim[2];
        if (ncell > 64L * static_cast<long>(live.size()) + 1000) {
            throw ResourceLimit("dem: beads spread over " + std::to_string(ncell) + " cells; a bead has left the container region");
        }
        auto cell_of = [&](int i, int d) {
            return std::min(dim[d] - 1, static_cast<long>((state_[i].x[d] - lo[d]) / cs));
        };
        // Each cell's beads in increasing index, side by side (a counting
        // sort of the live beads, which come in increasing index): a bead's
        // search walks a cell down from its last bead and stops at its own
        // index, so it visits only its partners-to-be, not the whole cell.
        std::vector<int>&start = cell_start_, &beads = cell_beads_, &cell = cell_of_live_;
        start.assign(ncell + 1, 0), cell.resize(live.size()), beads.resize(live.size());
        for (std::size_t a = 0; a < live.size(); ++a) {
            const int i = live[a];
            cell[a] = static_cast<int>((cell_of(i, 2) * dim[1] + cell_of(i, 1)) * dim[0] + cell_of(i, 0));
            ++start[cell[a] + 1];
        }
        for (long c = 0; c < ncell; ++c) start[c + 1] += start[c];
        {
            std::vector<int> fill(start.begin(), start.end() - 1);
            for (std::size_t a = 0; a < live.size(); ++a) beads[fill[cell[a]]++] = live[a];
        }
        // Their positions and radii in that order, side by side: a search
        // reads its neighbour cells' beads as contiguous runs.
        std::vector<CellBead>& packed = cell_packed_;
        packed.resize(live.size());
        for (std::size_t b = 0; b < live.size(); ++b) {
            const BeadState& s = state_[beads[b]];
            packed[b] = {s.x[0], s.x[1], s.x[2], s.r};
        }
        // The pairs of beads live[a0 .. a1) in (i, j) order, appended to out.
        // The three cells of a row of the 3 x 3 x 3 neighbourhood are one run
        // of the sorted beads; every bead of a run is tested without a branch
        // (j > i and within reach), the partners kept in a buffer and sorted.
        auto search = [&](std::size_t a0, std::size_t a1, std::vector<PairSlot>& out, std::vector<int>& partners) {
            partners.resize(live.size());
            int* const buf = partners.data();
            for (std::size_t a = a0; a < a1; ++a) {
                const int i = live[a];
                const double xi = state_[i].x[0], yi = state_[i].x[1], zi = state_[i].x[2], ri = state_[i].r;
                const long ci = cell_of(i, 0), cj = cell_of(i, 1), ck = cell_of(i, 2);
                const long i0 = std::max(ci - 1, 0L), i1 = std::min(ci + 1, dim[0] - 1);
                int found = 0;
                for (long cc = std::max(ck - 1, 0L); cc <= std::min(ck + 1, dim[2] - 1); ++cc)
                    for (long cb = std::max(cj - 1, 0L); cb <= std::min(cj + 1, dim[1] - 1); ++cb) {
                        const long row = (cc * dim[1] + cb) * dim[0];
                        for (int b = start[row + i0], b1 = start[row + i1 + 1]; b < b1; ++b) {
                            const CellBead& q = packed[b];
                            // The same operations as dot(x_i - x_j, ...) < (r_i + r_j + skin)^2.
                            const double dx = xi - q.x, dy = yi - q.y, dz = zi - q.z;
                            const double reach = ri + q.r + skin_;
                            const int j = beads[b];
                            buf[found] = j;
                            found += static_cast<int>((j > i) & (dx * dx + dy * dy + dz * dz < reach * reach));
                        }
                    }
                if (fixed_[i]) found = static_cast<int>(std::remove_if(buf, buf + found, [&](int j) { return fixed_[j] != 0; }) - buf);
                std::sort(buf, buf + found);
                for (int f = 0; f < found; ++f) {
                    PairSlot ps;
                    ps.i = i, ps.j = buf[f];
                    out.push_back(ps);
                }
            }
        };
        if (step_on_team_ && threads_ > 1) {
            // On the team: each thread a contiguous range of the beads, the
            // ranges' lists joined in order (the same list).
            thread_pairs_.resize(static_cast<std::size_t>(threads_));
            thread_partners_.resize(static_cast<std::size_t>(threads_));
#pragma omp parallel num_threads(threads_)
            {
                const int nt = omp_get_num_threads(), t = omp_get_thread_num();
                std::vector<PairSlot> mine;  // a local vector: the threads' headers would share a cache line
                mine.swap(thread_pairs_[t]);
                mine.clear();
                search(live.size() * t / nt, live.size() * (t + 1) / nt, mine, thread_partners_[t]);
                mine.swap(thread_pairs_[t]);
#pragma omp barrier
#pragma omp single
                for (int u = 0; u < nt; ++u) np.insert(np.end(), thread_pairs_[u].begin(), thread_pairs_[u].end());
            }
        } else {
            search(0, live.size(), np, partners_);
        }
    }
    // Keep the tangential history of contacts that persist.
    for (std::size_t a = 0, b = 0; a < np.size() && b < pairs_.size();) {
        const PairSlot &p = np[a], &q = pairs_[b];
        if (p.i == q.i && p.j == q.j) np[a].xi = q.xi, np[a++].j_prev = q.j_prev, ++b;
        else if (p.i < q.i || (p.i == q.i && p.j < q.j)) ++a;
        else ++b;
    }
    pairs_.swap(np);

    std::vector<WallSlot>& nw = new_walls_;
    nw.clear();
    for (int i : live) {
        if (fixed_[i]) continue;
        for (int wall = 0; wall < dem::kWallCount; ++wall) {
            if (wall == dem::kShutter && !shutter_) continue;
            if (walls_.contact(wall, state_[i].x, state_[i].r).overlap > -skin_) {
                WallSlot ws;
                ws.i = i, ws.wall = wall;
                nw.push_back(ws);
            }
        }
    }
    for (std::size_t a = 0, b = 0; a < nw.size() && b < wall_pairs_.size();) {
        const WallSlot &p = nw[a], &q = wall_pairs_[b];
        if (p.i == q.i && p.wall == q.wall) nw[a].xi = q.xi, nw[a++].j_prev = q.j_prev, ++b;
        else if (p.i < q.i || (p.i == q.i && p.wall < q.wall)) ++a;
        else ++b;
    }
    wall_pairs_.swap(nw);

    // Per-bead contact lists in pair order.
    adj_start_.assign(n + 1, 0);
    for (const PairSlot& p : pairs_) ++adj_start_[p.i + 1], ++adj_start_[p.j + 1];
    for (int i = 0; i < n; ++i) adj_start_[i + 1] += adj_start_[i];
    adj_.assign(adj_start_[n], 0);
    {
        std::vector<int> fill(adj_start_.begin(), adj_start_.end() - 1);
        for (int k = 0; k < static_cast<int>(pairs_.size()); ++k) {
            adj_[fill[pairs_[k].i]++] = k;
            adj_[fill[pairs_[k].j]++] = -k - 1;
        }
    }
    wadj_start_.assign(n + 1, 0);
    for (const WallSlot& p : wall_pairs_) ++wadj_start_[p.i + 1];
    for (int i = 0; i < n; ++i) wadj_start_[i + 1] += wadj_start_[i];
    wadj_.resize(wall_pairs_.size());
    for (int k = 0; k < static_cast<int>(wall_pairs_.size()); ++k) wadj_[k] = k;  // already sorted by bead
    pair_out_.resize(pairs_.size());
    wall_out_.resize(wall_pairs_.size());
    for (int i = 0; i < n; ++i) state_[i].x0 = state_[i].x;
    for (int i = 0; i < n; ++i) state_[i].fixed = fixed_[i] ? 1.0 : 0.0;
    free_.clear();
    for (int i = 0; i < n; ++i) {
        if (active(i)) free_.push_back(i);
    }
    active_count_ = static_cast<std::int64_t>(free_.size());
    for (PairSlot& p : pairs_) {
        p.rsum = state_[p.i].r + state_[p.j].r;
        p.inv_rmin = 1.0 / std::min(state_[p.i].r, state_[p.j].r);
        p.meff = 1.0 / ((fixed_[p.i] ? 0.0 : state_[p.i].inv_m) + (fixed_[p.j] ? 0.0 : state_[p.j].inv_m));
    }
    shares_.clear();
    need_rebuild_ = false;
}

void Engine::compute_shares(int nt) {
    const int n = static_cast<int>(state_.size());
    const int np = static_cast<int>(pairs_.size()), nw = static_cast<int>(wall_pairs_.size());
    // Work per bead: its pairs as i and its wall contacts (each a kernel
    // lane), and its integration; shares of about equal work.
    std::vector<int> first_pair(n + 1, np), first_wall(n + 1, nw);
    for (int k = np - 1; k >= 0; --k) first_pair[pairs_[k].i] = k;
    for (int k = nw - 1; k >= 0; --k) first_wall[wall_pairs_[k].i] = k;
    for (int i = n - 1; i >= 0; --i) {
        first_pair[i] = std::min(first_pair[i], first_pair[i + 1]);
        first_wall[i] = std::min(first_wall[i], first_wall[i + 1]);
    }
    auto work_before = [&](int i) { return static_cast<long>(first_pair[i]) + first_wall[i] + i; };
    const long total = work_before(n);
    shares_.assign(nt + 1, Share{});
    balancer_.rebalance();
    const std::vector<double>& fraction = balancer_.fractions(nt);
    double upto = 0.0;  // the fraction of the work before share t
    int i = 0;
    for (int t = 0; t <= nt; ++t) {
        const long want = t == nt ? total : static_cast<long>(upto * static_cast<double>(total));
        if (t < nt) upto += fraction[t];
        while (i < n && work_before(i) < want) ++i;
        Share& sh = shares_[t];
        sh.bead = t == nt ? n : i;
        sh.pair = first_pair[sh.bead], sh.wall = first_wall[sh.bead];
        sh.free = static_cast<int>(std::lower_bound(free_.begin(), free_.end(), sh.bead) - free_.begin());
    }
    first_share_.assign(n, -1);
    pair_store_.assign(np, 0);
    remote_beads_.resize(static_cast<std::size_t>(nt));
    std::vector<int> listed(n, -1);
    for (int t = 0; t < nt; ++t) {
        Share& sh = shares_[t];
        const int end = shares_[t + 1].bead;
        sh.first_remote_pair = shares_[t + 1].pair;
        std::vector<int>& remote = remote_beads_[t];
        remote.clear();
        for (int k = sh.pair; k < shares_[t + 1].pair; ++k) {
            const PairSlot& p = pairs_[k];
            if (p.j >= end) sh.first_remote_pair = std::min(sh.first_remote_pair, k);
            if (first_share_[p.i] < 0) first_share_[p.i] = t;
            if (first_share_[p.j] < 0) first_share_[p.j] = t;
            pair_store_[k] = first_share_[p.i] < t || first_share_[p.j] < t;
            if (p.j >= end && listed[p.j] != t) listed[p.j] = t, remote.push_back(p.j);
        }
    }
    for (int t = 0; t < nt; ++t) {
        Share& sh = shares_[t];
        const Share& next = shares_[t + 1];
        sh.gathered_end = sh.bead;
        for (int i = sh.bead; i < next.bead; ++i) {
            if (first_share_[i] >= 0 && first_share_[i] < t) sh.gathered_end = i + 1;
        }
        sh.wall_summed = static_cast<int>(
            std::lower_bound(wall_pairs_.begin() + sh.wall, wall_pairs_.begin() + next.wall, sh.gathered_end,
                             [](const WallSlot& w, int i) { return w.i < i; }) -
            wall_pairs_.begin());
        sh.free_summed = static_cast<int>(std::lower_bound(free_.begin() + sh.free, free_.begin() + next.free, sh.gathered_end) -
                                          free_.begin());
    }
    prefix_own_.resize(static_cast<std::size_t>(nt)), prefix_continued_.resize(static_cast<std::size_t>(nt));
    for (int t = 0; t < nt; ++t) {
        prefix_own_[t].clear(), prefix_continued_[t].clear();
        for (int f = shares_[t].free; f < shares_[t].free_summed; ++f) {
            const int i = free_[f];
            (first_share_[i] >= 0 && first_share_[i] < t ? prefix_continued_[t] : prefix_own_[t]).push_back(i);
        }
    }
}

// A contact's frame for its tangential force: the normal n = d / |d| with d,
// |d|^2 and 1/|d| (a wall contact: n, n, 1, 1), and un, the normal component
// of the contact point's velocity. The spring's rotation and the slip's
// tangential part start from d, not from n, so they do not wait for the
// square root and division that make n (docs/dem.md, tenth round).
struct TangentFrame {
    V3 n, d;
    double d2, inv_dist, un;
};

// The tangential force of one contact (Cundall-Strack): rotate the stored
// spring into the current tangent plane, extend it by the contact point's
// tangential slip, cap spring + dashpot at mu times the step's mean normal force.
[[gnu::always_inline]] inline V3 tangential_force(V3& xi, const TangentFrame& f, const V3& u, double tau, double fn,
                                                  double mt, double kt_per_m, double gt_per_m, double mu) {
    const V3 ut = dem::fused::nmadd(f.un, f.n, u);
    // Rotate the spring into the tangent plane keeping its length. The
    // length ratio squared is |xi|^2 |d|^2 / (|xi|^2 |d|^2 - (xi.d)^2)
    // (Lagrange's identity), so it needs neither n nor the projected spring;
    // nothing to do for a new spring.
    const double old2 = dem::fused::dot(xi, xi);
    if (old2 > 0.0) {
        const double xd = dem::fused::dot(xi, f.d), q = old2 * f.d2;
        const double den = dem::fused::fma(-xd, xd, q);
        xi = dem::fused::nmadd(xd * f.inv_dist, f.n, xi);
        if (den > 0.0) xi = std::sqrt(q / den) * xi;
    }
    xi = dem::fused::madd(tau, ut, xi);
    const double kt = kt_per_m * mt, gt = gt_per_m * mt;
    V3 ft = dem::fused::nmsub(kt, xi, gt * ut);
    // Coulomb cap compared squared: the square root only for a sliding contact.
    const double cap = mu * std::max(fn, 0.0);
    const double f2 = dem::fused::dot(ft, ft);
    if (f2 > cap * cap) {
        ft = (cap / std::sqrt(f2)) * ft;
        xi = (-1.0 / kt) * dem::fused::madd(gt, ut, ft);
    }
    return ft;
}

// One pair's impulses over the step (docs/dem.md, "Integration"); false when
// the pair does not touch within the step (its history is then cleared).
[[gnu::always_inline]] inline bool Engine::pair_impulse(PairSlot& p, Impulse& out, double& max_ov) const {
    const double dt = dt_;
    const int i = p.i, j = p.j;
    const V3 d = state_[i].x - state_[j].x;
    const double d2 = dem::fused::dot(d, d), reach = p.rsum + reach_;
    if (d2 > reach * reach) {  // farther apart than any closing within the step
        p.xi = {0, 0, 0}, p.j_prev = {0, 0, 0};
        return false;
    }
    const double dist = std::sqrt(d2), inv_dist = 1.0 / dist;
    const V3 n = inv_dist * d;  // from j to i
    const double ov = p.rsum - dist;
    const V3 vrel = state_[i].v - state_[j].v;
    // Normal components from d, scaled by 1/|d| once known (they need not wait for n).
    const double vn = inv_dist * dem::fused::dot(vrel, d), vv = dem::fused::dot(vrel, vrel);
    if (ov < 0.0 && dem::fused::fma(0.5 * dt * dt, dem::fused::fma(vv, inv_dist, 2.0 * acc_bound_),
                                    dem::fused::fma(-vn, dt, ov)) < 0.0) {
        // Apart, and cannot touch within this step.
        p.xi = {0, 0, 0}, p.j_prev = {0, 0, 0};
        return false;
    }
    // External acceleration of each bead: gravity and the bead's other
    // contacts, at their previous step's mean force. With it a pack at
    // rest is an exact fixed point (each contact balances the rest).
    const V3 ai = fixed_[i] ? V3{0, 0, 0} : dem::fused::madd(state_[i].inv_m_dt, state_[i].jtot - p.j_prev, g_);
    const V3 aj = fixed_[j] ? V3{0, 0, 0} : dem::fused::madd(state_[j].inv_m_dt, state_[j].jtot + p.j_prev, g_);
    const V3 arel = ai - aj;
    // The pair's separation also curves by its tangential motion
    // (|v_t|^2 / distance), which keeps the free-flight part second order.
    const double vt2 = std::max(0.0, dem::fused::fma(-vn, vn, vv));
    const dem::NormalStep s =
        prop_.step(ov, -vn, dem::fused::fma(-vt2, inv_dist, -(inv_dist * dem::fused::dot(arel, d))));
    if (s.time_in_contact <= 0.0) {
        p.xi = {0, 0, 0}, p.j_prev = {0, 0, 0};
        return false;
    }
    const double meff = p.meff;
    const double Jn = meff * s.j_per_m, Pn = meff * s.p_per_m;
    // The normal turns during the step: apply the impulse along the
    // normal at mid-step (free flight), second order like the rest.
    const V3 dm = dem::fused::madd(0.5 * dt, vrel, d);
    const V3 nm = (1.0 / std::sqrt(dem::fused::dot(dm, dm))) * dm;
    V3 ft{0, 0, 0};
    if (mu_ > 0.0) {
        const V3 u = vrel - dem::fused::cross(dem::fused::madd(state_[i].r, state_[i].w, state_[j].r * state_[j].w), n);
        // u . n = vn: the spin's part, (W x n) . n, is zero.
        ft = tangential_force(p.xi, {n, d, d2, inv_dist, vn}, u, s.time_in_contact, Jn * inv_dt_, 2.0 / 7.0 * meff,
                              kt_per_m_, gt_per_m_, mu_);
    }
    const V3 nxf = dem::fused::cross(n, ft);
    out.J = dem::fused::madd(dt, ft, Jn * nm);
    out.P = dem::fused::madd(0.5 * dt * dt, ft, Pn * nm);
    out.Ti = (-state_[i].r * dt) * nxf;
    out.Tj = (-state_[j].r * dt) * nxf;
    p.j_prev = out.J;
    out.overlap_rel = ov * p.inv_rmin;
    max_ov = std::max(max_ov, out.overlap_rel);
    return true;
}

// One wall contact's impulses over the step; false when not touching.
[[gnu::always_inline]] inline bool Engine::wall_impulse(WallSlot& p, Impulse& out, double& max_ov) const {
    const double dt = dt_;
    const int i = p.i;
    const dem::WallContact c = walls_.contact(p.wall, state_[i].x, state_[i].r);
    const V3& n = c.normal;
    double curve = 0.0;
    if (c.curvature != 0.0) {
        const V3 vt = state_[i].v - dot(state_[i].v, n) * n - dot(state_[i].v, c.along) * c.along;
        curve = c.curvature * dot(vt, vt);
    }
    const V3 ai = g_ + state_[i].inv_m_dt * (state_[i].jtot - p.j_prev);
    const double vn = dot(state_[i].v, n);
    const dem::NormalStep s = prop_.step(c.overlap, -vn, -dot(ai, n) + curve);
    if (s.time_in_contact <= 0.0) {
        p.xi = {0, 0, 0}, p.j_prev = {0, 0, 0};
        return false;
    }
    const double meff = mass_[i];
    const double Jn = meff * s.j_per_m, Pn = meff * s.p_per_m;
    const V3 nm = c.curvature != 0.0 ? walls_.contact(p.wall, state_[i].x + (0.5 * dt) * state_[i].v, state_[i].r).normal : n;
    V3 ft{0, 0, 0};
    if (mu_ > 0.0) {
        const V3 u = state_[i].v - cross(state_[i].r * state_[i].w, n);
        ft = tangential_force(p.xi, {n, n, 1.0, 1.0, vn}, u, s.time_in_contact, Jn * inv_dt_, 2.0 / 7.0 * meff,
                              kt_per_m_, gt_per_m_, mu_);
    }
    out.J = Jn * nm + dt * ft;
    out.P = Pn * nm + 0.5 * dt * dt * ft;
    out.Ti = (-state_[i].r * dt) * cross(n, ft);
    out.Tj = {0, 0, 0};
    p.j_prev = out.J;
    out.overlap_rel = c.overlap / state_[i].r;
    max_ov = std::max(max_ov, out.overlap_rel);
    return true;
}

dem::PairKernelState Engine::kernel_state() const {
    dem::PairKernelState st;
    st.bead = state_.data();
    st.g = g_, st.dt = dt_, st.inv_dt = inv_dt_, st.reach = reach_, st.acc_bound = acc_bound_;
    prop_.coefficients(st.phi, st.inv_w0sq);
    st.mu = mu_, st.kt_per_m = kt_per_m_, st.gt_per_m = gt_per_m_;
    return st;
}

namespace {

// Pair k's impulses added to its two beads' sums (the one-thread path).
inline void add_pair(BeadSum* acc, const PairSlot& p, const Impulse& o) {
    BeadSum &a = acc[p.i], &b = acc[p.j];
    quad(a.J) += quad(o.J), quad(a.P) += quad(o.P), quad(a.T) += quad(o.Ti);
    quad(b.J) -= quad(o.J), quad(b.P) -= quad(o.P), quad(b.T) += quad(o.Tj);
}

// A wall contact's impulses added to its bead's sums.
inline void add_wall(BeadSum* acc, const WallSlot& p, const Impulse& o) {
    BeadSum& a = acc[p.i];
    quad(a.J) += quad(o.J), quad(a.P) += quad(o.P), quad(a.T) += quad(o.Ti);
}

}  // namespace

// Built twice: with FMA, the scalar contact code's std::fma is one instruction
// (dem/fused.hpp); elsewhere it is libm's.
TOMODEM_FMA_CLONES void Engine::scalar_pair(int k, BeadSum* acc, const char* store, double& max_ov) {
    Impulse o;
    const bool keep = store && store[k];
    Impulse& out = keep ? pair_out_[k] : o;
    if (pair_impulse(pairs_[k], out, max_ov)) {
        add_pair(acc, pairs_[k], out);
    } else if (keep) {
        out.overlap_rel = -1.0;
    }
}

void Engine::pair_range(int k0, int k1, std::vector<int>& cand, double& max_ov, const dem::PairKernelState& st,
                        BeadSum* acc, const char* store) {
    auto scalar = [&](int k) { scalar_pair(k, acc, store, max_ov); };
    if (!vector_kernel_) {
        for (int k = k0; k < k1; ++k) scalar(k);
        return;
    }
    // The kernel's lanes are filled with the pairs that pass the scalar
    // code's first test (within reach); the others are cleared as it does.
    // Written through a plain pointer, not push_back: the threads' lists sit
    // side by side in thread_cand_, and a vector's end pointer rewritten per
    // candidate bounced their shared cache line between the cores.
    cand.resize(static_cast<std::size_t>(std::max(0, k1 - k0)));
    int* const cp = cand.data();
    int nc = 0;
    for (int k = k0; k < k1; ++k) {
        PairSlot& p = pairs_[k];
        const V3 d = state_[p.i].x - state_[p.j].x;
        const double reach = p.rsum + reach_;
        if (dot(d, d) > reach * reach) {
            p.xi = {0, 0, 0}, p.j_prev = {0, 0, 0};
            if (store && store[k]) pair_out_[k].overlap_rel = -1.0;
        } else {
            cp[nc++] = k;
        }
    }
    Impulse o4[4];
    Impulse* out[4] = {&o4[0], &o4[1], &o4[2], &o4[3]};
    int c = 0;
    for (; c + 4 <= nc; c += 4) {
        PairSlot* const lanes[4] = {&pairs_[cp[c]], &pairs_[cp[c + 1]], &pairs_[cp[c + 2]], &pairs_[cp[c + 3]]};
        // Any lane to keep: the kernel stores all four (the others' slots are
        // read by no one), into their own places.
        const bool keep = store && (store[cp[c]] | store[cp[c + 1]] | store[cp[c + 2]] | store[cp[c + 3]]);
        for (int l = 0; l < 4; ++l) out[l] = keep ? &pair_out_[cp[c + l]] : &o4[l];
        const unsigned m = dem::pair_impulses4(st, lanes, out, acc, keep, max_ov);
        if (!(m & dem::kScalarLanes)) continue;  // every lane done by the kernel
        // Some lane needs the scalar code: the kernel has stored every lane
        // and added nothing; lanes are finished here in order.
        for (int l = 0; l < 4; ++l) {
            if (m & (16u << l)) {
                scalar(cp[c + l]);
            } else if (m & (1u << l)) {
                max_ov = std::max(max_ov, out[l]->overlap_rel);
                add_pair(acc, *lanes[l], *out[l]);
            }
        }
    }
    for (; c < nc; ++c) scalar(cp[c]);
}

dem::WallKernelState Engine::wall_kernel_state() const {
    dem::WallKernelState st;
    st.bead = state_.data(), st.mass = mass_.data(), st.walls = &walls_;
    st.g = g_, st.dt = dt_, st.inv_dt = inv_dt_;
    prop_.coefficients(st.phi, st.inv_w0sq);
    st.mu = mu_, st.kt_per_m = kt_per_m_, st.gt_per_m = gt_per_m_;
    return st;
}

// Built twice, as scalar_pair.
TOMODEM_FMA_CLONES void Engine::scalar_wall(int k, BeadSum* acc, double& max_ov) {
    Impulse o;
    Impulse& out = acc ? o : wall_out_[k];
    if (wall_impulse(wall_pairs_[k], out, max_ov)) {
        if (acc) add_wall(acc, wall_pairs_[k], out);
    } else if (!acc) {
        out.overlap_rel = -1.0;
    }
}

void Engine::wall_range(int k0, int k1, double& max_ov, const dem::WallKernelState& st, BeadSum* acc) {
    auto scalar = [&](int k) { scalar_wall(k, acc, max_ov); };
    int k = k0;
    if (vector_kernel_) {
        Impulse o4[4];
        Impulse* out[4] = {&o4[0], &o4[1], &o4[2], &o4[3]};
        for (; k + 4 <= k1; k += 4) {
            WallSlot* const lanes[4] = {&wall_pairs_[k], &wall_pairs_[k + 1], &wall_pairs_[k + 2], &wall_pairs_[k + 3]};
            if (!acc) {
                for (int l = 0; l < 4; ++l) out[l] = &wall_out_[k + l];
            }
            const unsigned m = dem::wall_impulses4(st, lanes, out, acc, max_ov);
            if (!(m & dem::kScalarLanes)) continue;
            for (int l = 0; l < 4; ++l) {
                if (m & (16u << l)) {
                    scalar(k + l);
                } else {
                    max_ov = std::max(max_ov, out[l]->overlap_rel);
                    if (acc) add_wall(acc, *lanes[l], *out[l]);
                }
            }
        }
    }
    for (; k < k1; ++k) scalar(k);
}

void Engine::step() {
    const int np = static_cast<int>(pairs_.size()), nw = static_cast<int>(wall_pairs_.size());
    const int n = static_cast<int>(state_.size());
    const double dt = dt_;
    const V3 gdt = dt * g_, gdt2 = (0.5 * dt * dt) * g_;
    double max_ov = 0.0, max_ov_wall = 0.0, max_v2 = 0.0, max_d2 = 0.0, max_a2 = dot(g_, g_), min_h = 1e300;
    // No pair can close more than this within the step: both beads at the
    // largest speed, plus the largest external acceleration the propagator
    // may be given (a no-contact verdict here is the propagator's own).
    reach_ = 2.0 * step_max_speed_ * dt + 0.5 * dt * dt * 2.0 * acc_bound_;
    // A free bead moves by its summed impulses; J, P, T are summed in the
    // bead's fixed contact order (pairs by index, then walls), whichever path.
    // The maxima are passed in, not captured: inside the parallel loop they
    // must be the reduction's private copies.
    auto integrate = [this, dt, &gdt, &gdt2](int i, const V3& J, const V3& P, const V3& T, double& max_a2, double& max_v2,
                                             double& max_d2, double& min_h) {
        const double im = state_[i].inv_m;
        state_[i].jtot = J;
        const V3 acc = g_ + state_[i].inv_m_dt * J;
        max_a2 = std::max(max_a2, dot(acc, acc));
        state_[i].x = state_[i].x + dt * state_[i].v + gdt2 + im * P;
        state_[i].v = state_[i].v + gdt + im * J;
        state_[i].w = state_[i].w + state_[i].inv_I * T;
        max_v2 = std::max(max_v2, dot(state_[i].v, state_[i].v));
        const V3 moved = state_[i].x - state_[i].x0;
        disp2_[i] = dot(moved, moved);
        max_d2 = std::max(max_d2, disp2_[i]);
        min_h = std::min(min_h, walls_.height(state_[i].x));
    };
    const dem::BeadKernelState bs{g_, gdt, gdt2, dt, walls_.hole_centre(), walls_.bottom_normal()};
    const bool parallel = step_on_team_ && np + nw >= opt_.parallel_min_contacts;
    if (!parallel) {
        // One thread: each contact adds its impulses to its two beads as soon
        // as they are known. Pairs are visited in index order, so every bead
        // sums exactly the terms, in exactly the order, of the gather below.
        acc_.assign(n, BeadSum{});
        pair_range(0, np, cand_, max_ov, kernel_state(), acc_.data(), nullptr);
        wall_range(0, nw, max_ov_wall, wall_kernel_state(), acc_.data());
        const int nf = static_cast<int>(free_.size());
        int f = 0;
        if (vector_kernel_) {
            dem::StepExtremes ext{max_a2, max_v2, max_d2, min_h};
            f = dem::integrate_beads4(bs, free_.data(), nf, state_.data(), acc_.data(), disp2_.data(), ext);
            max_a2 = ext.a2, max_v2 = ext.v2, max_d2 = ext.d2, min_h = ext.min_h;
        }
        for (; f < nf; ++f) {
            const int i = free_[f];
            integrate(i, acc_[i].J, acc_[i].P, acc_[i].T, max_a2, max_v2, max_d2, min_h);
        }
    } else {
        const dem::PairKernelState st = kernel_state();
        const dem::WallKernelState wst = wall_kernel_state();
        const dem::StepExtremes ext0{max_a2, max_v2, max_d2, min_h};  // each thread's fold starts here
        if (static_cast<int>(shares_.size()) != threads_ + 1) compute_shares(threads_);
        using Clock = std::chrono::steady_clock;
        const std::int64_t seq = team_step_++;
#pragma omp parallel num_threads(threads_)
        {
            const int nt = omp_get_num_threads(), t = omp_get_thread_num();
            const Clock::time_point a_start = Clock::now();
            if (static_cast<int>(shares_.size()) != nt + 1) {  // a smaller team than asked for
#pragma omp barrier
#pragma omp single
                compute_shares(nt);
            }
            const Share &sh = shares_[t], &sh_next = shares_[t + 1];
            std::vector<int>& cand = thread_cand_[t];
            double my_max = 0.0;
            // Each thread sums its share of the pairs into its own per-bead
            // sums, as the one-thread path does, and keeps the impulses of the
            // pairs pair_store_ marks: a bead whose first pair lies in an
            // earlier share continues that share's sum with them, in pair order.
            std::vector<BeadSum>& mine = thread_acc_[t];
            mine.resize(n);
            // The sums of the later shares' beads were read by their thread's
            // gather last step: asked back for now, zeroed just before the
            // first pair that adds to one.
            for (int j : remote_beads_[t]) prefetch_for_write(&mine[j].J), prefetch_for_write(&mine[j].T);
            std::fill(mine.begin() + sh.bead, mine.begin() + sh_next.bead, BeadSum{});
            // The later shares' beads this share's pairs read (its last pairs)
            // are asked for 40 % of the way through: early enough to arrive,
            // late enough that their own thread, which takes those beads'
            // pairs first, is done with them: asked for at the start, they
            // cost that thread its own reads of them (its first fifth of
            // pairs ran a third slower per pair than the rest; a line
            // written on one core and read on another every step seems to
            // move rather than be shared). S4_5 on the team: 1.70 -> 1.63 s.
            const int mid = std::min(sh.first_remote_pair, sh.pair + 2 * (sh_next.pair - sh.pair) / 5);
            pair_range(sh.pair, mid, cand, my_max, st, mine.data(), pair_store_.data());
            for (int j : remote_beads_[t]) {  // the pair kernel reads x, v, w and jtot: the record's first two lines
                const char* const a = reinterpret_cast<const char*>(&state_[j]);
                __builtin_prefetch(a), __builtin_prefetch(a + 64);
                mine[j] = BeadSum{};
            }
            pair_range(mid, sh_next.pair, cand, my_max, st, mine.data(), pair_store_.data());
            // The share's own beads' wall contacts: kept for the gathered
            // beads, added to the sums of the others (after all their pairs,
            // as on one thread).
            wall_range(sh.wall, sh.wall_summed, my_max, wst, nullptr);
            wall_range(sh.wall_summed, sh_next.wall, my_max, wst, mine.data());
#pragma omp critical(tomodem_dem_max_overlap)
            max_ov = std::max(max_ov, my_max);
            summed_[t].step.store(seq, std::memory_order_release);
            const Clock::time_point summed_at = Clock::now();
            // No barrier: a thread's beads depend on the earlier threads'
            // sums only where they are gathered, and no earlier thread reads
            // the others (its pairs reach only the gathered beads of the later
            // shares). So the beads whose sums are this thread's own are
            // integrated at once, while the earlier threads finish their pairs
            // (a bead's integration depends on nothing but its own sum, so the
            // order changes no bit); then the thread waits for those threads
            // and gathers. Thread 0 never waits; the region's end is the one
            // barrier of the step.
            const int fg = sh.free_summed, f1 = sh_next.free;
            const std::vector<int>&own = prefix_own_[t], &continued = prefix_continued_[t];
            BeadSum* const total = mine.data();
            dem::StepExtremes ext = ext0;
            auto integrate_list = [&](const int* beads, int count) {
                int f = 0;
                if (vector_kernel_) f += dem::integrate_beads4(bs, beads, count, state_.data(), total, disp2_.data(), ext);
                for (; f < count; ++f) {
                    const int i = beads[f];
                    integrate(i, total[i].J, total[i].P, total[i].T, ext.a2, ext.v2, ext.d2, ext.min_h);
                }
            };
            // A bead's total in its fixed contact order, into this thread's
            // sums (a bead reads and writes only its own entries): the first
            // share's sum of its pairs, the later shares' terms, its walls.
            auto gather = [&](const std::vector<int>& beads) {
                for (const int i : beads) {
                    const int t_first = first_share_[i];
                    // A bead without pairs, or with all of them in this share, has its sum here.
                    const BeadSum& sum = thread_acc_[t_first < 0 ? t : t_first][i];
                    V3 J = sum.J, P = sum.P, T = sum.T;
                    if (t_first >= 0 && t_first < t) {  // contacts in pair order: the first share's sum, then the later shares' terms
                        auto pair_of = [](int code) { return code >= 0 ? code : -code - 1; };
                        const int a0 = adj_start_[i], a1 = adj_start_[i + 1];
                        const int share_end = shares_[t_first + 1].pair;
                        for (int a = a0; a < a1; ++a) {
                            const int code = adj_[a], k = pair_of(code);
                            if (k < share_end) continue;  // in the first share's sum
                            const Impulse& o = pair_out_[k];
                            if (o.overlap_rel == -1.0) continue;  // not touching this step
                            if (code >= 0) {
                                J = J + o.J, P = P + o.P, T = T + o.Ti;
                            } else {
                                J = J - o.J, P = P - o.P, T = T + o.Tj;
                            }
                        }
                    }
                    for (int a = wadj_start_[i]; a < wadj_start_[i + 1]; ++a) {
                        const Impulse& o = wall_out_[wadj_[a]];
                        if (o.overlap_rel == -1.0) continue;
                        J = J + o.J, P = P + o.P, T = T + o.Ti;
                    }
                    total[i].J = J, total[i].P = P, total[i].T = T;
                }
            };
            integrate_list(free_.data() + fg, f1 - fg);
            gather(own);
            integrate_list(own.data(), static_cast<int>(own.size()));
            // What the shares balance: thread 0's pairs against the later
            // threads' pairs and first integrations, the work before they
            // wait for thread 0 (thread 0 integrates its beads while they
            // gather theirs; the step takes about that work plus the gather).
            balancer_.record(t, std::chrono::duration<double>((t == 0 ? summed_at : Clock::now()) - a_start).count());
            if (!continued.empty()) {
                for (int u = 0; u < t; ++u) {
                    for (int spin = 0; summed_[u].step.load(std::memory_order_acquire) != seq; ++spin) {
                        if (spin < 4096) spin_pause();
                        else std::this_thread::yield();  // the thread waited for has lost its core
                    }
                }
                for (const int i : continued) {
                    const BeadSum& sum = thread_acc_[first_share_[i]][i];
                    __builtin_prefetch(&sum.J), __builtin_prefetch(&sum.T);
                    const char* const a = reinterpret_cast<const char*>(&state_[i]);  // its first two lines, read by another core's pairs
                    prefetch_for_write(a), prefetch_for_write(a + 64);
                }
                gather(continued);
                integrate_list(continued.data(), static_cast<int>(continued.size()));
            }
            // Maxima and minimum are exact whatever the order they are folded in.
#pragma omp critical(tomodem_dem_extremes)
            {
                max_a2 = std::max(max_a2, ext.a2), max_v2 = std::max(max_v2, ext.v2);
                max_d2 = std::max(max_d2, ext.d2), min_h = std::min(min_h, ext.min_h);
            }
        }
    }
    step_max_overlap_ = std::max(max_ov, max_ov_wall);
    // Bound on the external acceleration a contact sees next step (b of the
    // propagator is built from these lagged forces); doubled for margin.
    acc_bound_ = 2.0 * std::sqrt(max_a2);
    step_max_speed_ = std::sqrt(max_v2);
    step_max_disp_ = std::sqrt(max_d2);
    if (!std::isfinite(max_v2)) throw NotConverged("dem: a bead velocity became non-finite; reduce time_step_s");
    step_min_height_ = min_h;
    // A pair missing from the list has d > r_i + r_j + skin at the rebuild;
    // it can touch within the next step only if the two beads have moved,
    // together, by more than skin minus what they may close in that step
    // (reach_ of the next step). Checked with the two largest displacements,
    // not twice the largest: one fast bead alone no longer triggers a
    // rebuild at half the skin. Walls are covered too (one bead, d1 <= d1 + d2).
    const double reach_next = 2.0 * step_max_speed_ * dt + dt * dt * acc_bound_;
    if (2.0 * step_max_disp_ + reach_next > skin_) {
        double d1 = 0.0, d2 = 0.0;  // the two largest squared displacements
        for (int i : free_) {
            const double q = disp2_[i];
            if (q > d1) d2 = d1, d1 = q;
            else if (q > d2) d2 = q;
        }
        if (std::sqrt(d1) + std::sqrt(d2) + reach_next > skin_) need_rebuild_ = true;
    }
}

double Engine::max_overlap_rel(bool include_fixed_pairs) const {
    double best = 0.0;
    for (const PairSlot& p : pairs_) {
        const double ov = state_[p.i].r + state_[p.j].r - norm(state_[p.i].x - state_[p.j].x);
        best = std::max(best, ov / std::min(state_[p.i].r, state_[p.j].r));
    }
    for (int i = 0; i < static_cast<int>(state_.size()); ++i) {
        if (!alive_[i] || (fixed_[i] && !include_fixed_pairs)) continue;
        for (int wall = 0; wall < dem::kWallCount; ++wall) {
            if (wall == dem::kShutter && !shutter_) continue;
            best = std::max(best, walls_.contact(wall, state_[i].x, state_[i].r).overlap / state_[i].r);
        }
    }
    return best;
}

EnergySample Engine::energies() const {
    EnergySample e;
    for (std::size_t i = 0; i < state_.size(); ++i) {
        if (!alive_[i]) continue;
        e.potential_J -= mass_[i] * dot(g_, state_[i].x);
        if (fixed_[i]) continue;
        e.kinetic_J += 0.5 * mass_[i] * dot(state_[i].v, state_[i].v) + 0.5 / state_[i].inv_I * dot(state_[i].w, state_[i].w);
    }
    for (const PairSlot& p : pairs_) {
        if (fixed_[p.i] && fixed_[p.j]) continue;  // immobilised together: no spring between them acts
        const double ov = state_[p.i].r + state_[p.j].r - norm(state_[p.i].x - state_[p.j].x);
        if (ov <= 0.0) continue;
        const double meff = 1.0 / ((fixed_[p.i] ? 0.0 : state_[p.i].inv_m) + (fixed_[p.j] ? 0.0 : state_[p.j].inv_m));
        e.elastic_J += 0.5 * meff * (w0sq_ * ov * ov + 2.0 / 7.0 * kt_per_m_ * dot(p.xi, p.xi));
    }
    for (const WallSlot& p : wall_pairs_) {
        const double ov = walls_.contact(p.wall, state_[p.i].x, state_[p.i].r).overlap;
        if (ov <= 0.0) continue;
        e.elastic_J += 0.5 * mass_[p.i] * (w0sq_ * ov * ov + 2.0 / 7.0 * kt_per_m_ * dot(p.xi, p.xi));
    }
    return e;
}

BeadList Engine::bead_list() const {
    BeadList out;
    out.reserve(state_.size());
    for (std::size_t i = 0; i < state_.size(); ++i) {
        if (!alive_[i]) continue;
        Bead b = scene_.beads[i];
        b.centre_um = 1e6 * state_[i].x;
        b.velocity_um_s = 1e6 * state_[i].v;
        b.angular_velocity_rad_s = state_[i].w;
        b.fixed = fixed_[i] != 0;
        out.push_back(std::move(b));
    }
    return out;
}

SimulationResult Engine::run(const Progress& progress) {
    const auto wall_start = std::chrono::steady_clock::now();
    SimulationResult res;
    res.largest_stable_time_step_s = largest_stable_time_step(scene_.material);
    const SimulationObserver& obs = opt_.observer;

    // Initial overlaps, with every bead free.
    shutter_ = !scene_.phases.empty() && scene_.phases[0].hole == HoleState::Closed;
    rebuild();
    res.initial_max_overlap_rel = max_overlap_rel(true);
    res.run_max_overlap_rel = res.initial_max_overlap_rel;

    std::int64_t total_steps = 0;
    std::vector<std::int64_t> phase_steps;
    for (const Phase& p : scene_.phases) {
        phase_steps.push_back(std::max<std::int64_t>(1, std::llround(p.duration_s / dt_)));
        total_steps += phase_steps.back();
    }
    const std::int64_t snap_stride = scene_.snapshot_every_s > 0 ? std::max<std::int64_t>(1, std::llround(scene_.snapshot_every_s / dt_)) : 0;
    const std::int64_t energy_stride = opt_.energy_every_s > 0 ? std::max<std::int64_t>(1, std::llround(opt_.energy_every_s / dt_)) : 0;
    const std::int64_t report_stride = std::max<std::int64_t>(1, total_steps / 200);

    set_phase(scene_.phases[0]);
    rebuild();
    const EnergySample e_start = energies();
    const double total0 = e_start.kinetic_J + e_start.elastic_J + e_start.potential_J;
    auto sample = [&](double t) {
        EnergySample e = energies();
        e.time_s = t;
        e.dissipated_J = total0 - (e.kinetic_J + e.elastic_J + e.potential_J) - removed_energy_;
        return e;
    };
    auto snapshot = [&](const std::function<void(const SimulationSnapshot&)>& cb, double t, std::int64_t s, const std::string& ph) {
        if (!cb) return;
        const BeadList beads = bead_list();
        cb(SimulationSnapshot{t, s, ph, &beads});
    };
    if (obs.on_energy) obs.on_energy(sample(0.0));
    snapshot(obs.on_snapshot, 0.0, 0, scene_.phases[0].name);

    const double quiet_s = 0.02, slow_m_s = 1e-3;
    double last_busy_t = 0.0;
    bool hole_open_all_quiet_window = false;
    std::int64_t s = 0;
    for (std::size_t ph = 0; ph < scene_.phases.size(); ++ph) {
        const Phase& phase = scene_.phases[ph];
        if (ph > 0) set_phase(phase);
        std::vector<V3> start(state_.size());
        for (std::size_t i = 0; i < state_.size(); ++i) start[i] = state_[i].x;
        std::vector<char> alive_start = alive_;
        int discharged_here = 0;
        const Progress pp = progress.sub(static_cast<double>(s) / total_steps,
                                         static_cast<double>(s + phase_steps[ph]) / total_steps, phase.name);
        for (std::int64_t k = 0; k < phase_steps[ph]; ++k) {
            if (need_rebuild_) rebuild();
            step_on_team_ = opt_.tune_threads ? tuner_.threaded(s) : threads_ > 1;
            if (tuner_.probing()) {
                const auto t0 = std::chrono::steady_clock::now();
                step();
                tuner_.record(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
            } else {
                step();
            }
            res.team_steps += step_on_team_;
            ++s;
            res.particle_steps += active_count_;
            const double t = s * dt_;
            res.run_max_overlap_rel = std::max(res.run_max_overlap_rel, step_max_overlap_);
            res.max_speed_m_s = std::max(res.max_speed_m_s, step_max_speed_);
            if (step_max_speed_ > slow_m_s) last_busy_t = t;
            // Beads whose centre fell below the shutter level have left.
            for (std::size_t i = 0; step_min_height_ < -walls_.hole_depth() && i < state_.size(); ++i) {
                if (alive_[i] && !fixed_[i] && walls_.height(state_[i].x) < -walls_.hole_depth()) {
                    removed_energy_ += 0.5 * mass_[i] * dot(state_[i].v, state_[i].v) + 0.5 / state_[i].inv_I * dot(state_[i].w, state_[i].w) -
                                       mass_[i] * dot(g_, state_[i].x);
                    alive_[i] = 0;
                    res.discharged_ids.push_back(scene_.beads[i].id);
                    ++discharged_here;
                    last_busy_t = t;
                    need_rebuild_ = true;
                }
            }
            if (energy_stride && s % energy_stride == 0 && obs.on_energy) obs.on_energy(sample(t));
            if (snap_stride && s % snap_stride == 0) snapshot(obs.on_snapshot, t, s, phase.name);
            if (k % report_stride == 0) pp.report(static_cast<double>(k) / phase_steps[ph]);
        }
        PhaseSummary sum;
        sum.name = phase.name;
        sum.discharged = discharged_here;
        for (std::size_t i = 0; i < state_.size(); ++i) {
            if (alive_[i] && alive_start[i]) sum.max_displacement_um = std::max(sum.max_displacement_um, 1e6 * norm(state_[i].x - start[i]));
        }
        sum.beads = bead_list();
        snapshot(obs.on_phase_end, s * dt_, s, phase.name);
        res.phases.push_back(std::move(sum));
        pp.report(1.0);
    }
    const double t_end = s * dt_;
    // Jammed (CONTRACT.md): the hole was open over the whole last 20 ms, and
    // no bead left or moved faster than 1 mm/s then.
    double open_since = t_end;
    {
        double t = t_end;
        for (std::size_t ph = scene_.phases.size(); ph-- > 0;) {
            if (scene_.phases[ph].hole != HoleState::Open) break;
            t -= phase_steps[ph] * dt_;
            open_since = t;
        }
    }
    hole_open_all_quiet_window = t_end - open_since >= quiet_s - 0.5 * dt_;
    res.jammed = hole_open_all_quiet_window && last_busy_t <= t_end - quiet_s + 0.5 * dt_;
    res.steps = s;
    res.simulated_s = t_end;
    res.final_energy = sample(t_end);
    if (energy_stride == 0 || s % energy_stride != 0) {
        if (obs.on_energy) obs.on_energy(res.final_energy);
    }
    if (!(snap_stride && s % snap_stride == 0)) snapshot(obs.on_snapshot, t_end, s, scene_.phases.back().name);
    if (need_rebuild_) rebuild();
    res.max_overlap_rel = max_overlap_rel(false);
    res.beads = bead_list();
    res.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
    return res;
}

}  // namespace

SimulationResult simulate(const Scene& scene, const SimulationOptions& options, const Progress& progress) {
    validate_scene(scene, options);
    Engine engine(scene, options);
    return engine.run(progress);
}

}  // namespace tomodem
