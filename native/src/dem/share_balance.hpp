// How the thread team splits the beads, a matter of speed only: whatever
// the split, every bead sums its contacts in the same order and the bits are
// the same (docs/dem.md, "Neighbours, threads, determinism"). The engine
// first splits by counted work (pairs, wall contacts, beads); but a contact
// in a flowing region costs more than one in a settled heap (more of them
// enter and leave contact and go to the scalar code), and the share that
// reads its neighbour's beads pays for the cache lines that cross between
// cores. So each thread times its own work, not its waits, step by step,
// and at each new split the counted work is weighted by the measured cost
// per unit: thread t's share of the work becomes proportional to
// f_t / busy_t (the work it did per second), damped by half.
#pragma once

#include <algorithm>
#include <array>
#include <vector>

namespace tomodem::dem {

class ShareBalancer {
public:
    // Per thread, the fraction of the counted work its share should hold.
    const std::vector<double>& fractions(int nt) {
        if (static_cast<int>(fraction_.size()) != nt) {
            fraction_.assign(nt, 1.0 / nt);
            clocks_.assign(nt, Clock{});
        }
        return fraction_;
    }
    // Thread t worked (not waited) this long over one step.
    void record(int t, double seconds) {
        Clock& c = clocks_[t];
        c.busy[c.count++ % kSamples] = seconds;
    }
    // A new split: the fractions moved towards equal busy times, from the
    // median step of each thread since the last split (a thread that lost
    // its core for a scheduler tick skews one sample, not the split).
    void rebalance() {
        const int nt = static_cast<int>(fraction_.size());
        std::vector<double> rate(nt);
        double sum = 0.0;
        for (int t = 0; t < nt; ++t) {
            Clock& c = clocks_[t];
            if (c.count < kMinSamples) return;  // too few steps on the team since the last split
            const int k = std::min(c.count, kSamples);
            std::nth_element(c.busy.begin(), c.busy.begin() + k / 2, c.busy.begin() + k);
            const double busy = c.busy[k / 2];
            if (!(busy > 0.0)) return;
            rate[t] = fraction_[t] / busy;
            sum += rate[t];
        }
        for (int t = 0; t < nt; ++t) {
            const double want = rate[t] / sum;
            fraction_[t] = std::clamp(0.5 * (fraction_[t] + want), 0.25 / nt, 1.0 - 0.25 / nt);
        }
        double total = 0.0;
        for (double f : fraction_) total += f;
        for (double& f : fraction_) f /= total;
        for (Clock& c : clocks_) c.count = 0;
    }

private:
    static constexpr int kSamples = 64, kMinSamples = 16;
    struct alignas(64) Clock {  // one cache line (and more) per thread: written every step
        std::array<double, kSamples> busy{};
        int count = 0;
    };
    std::vector<double> fraction_;
    std::vector<Clock> clocks_;
};

}  // namespace tomodem::dem
