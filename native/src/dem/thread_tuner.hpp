// Which path a DEM step takes, one thread or the team, is a matter of speed
// only: both give the same bits (docs/dem.md, "Neighbours, threads,
// determinism"). On a quiet machine the team wins; on a shared one a thread
// that waits at a barrier can lose its core for a scheduler tick and the
// team loses, by up to an order of magnitude. So the engine probes both
// now and then, a few steps each, and keeps the faster until the next probe;
// probes grow rarer while the verdict stays the same.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>

namespace tomodem::dem {

class ThreadTuner {
public:
    explicit ThreadTuner(bool enabled) : enabled_(enabled) {}

    // Whether step s runs on the team.
    bool threaded(std::int64_t s) {
        if (!enabled_) return false;
        if (left_ == 0 && s >= next_probe_) left_ = 2 * kProbe, step_ = s;
        if (left_ > 0) return left_ <= kProbe;  // first half of a probe on one thread, second on the team
        return use_team_;
    }
    bool probing() const { return left_ > 0; }
    // The wall time of the step just run while probing.
    void record(double seconds) {
        if (left_ > kProbe) serial_[2 * kProbe - left_] = seconds;
        else team_[kProbe - left_] = seconds;
        if (--left_ > 0) return;
        // The team must win clearly: a tie goes to one thread, which leaves
        // the other core to whatever else runs.
        const bool team = median(team_) < 0.9 * median(serial_);
        period_ = team == use_team_ ? std::min(2 * period_, kMaxPeriod) : kFirstPeriod;
        use_team_ = team;
        next_probe_ = step_ + 2 * kProbe + period_;
    }
    bool team() const { return use_team_; }

private:
    static constexpr int kProbe = 16;                 // steps per half probe
    static constexpr std::int64_t kFirstPeriod = 1000, kMaxPeriod = 32000;
    static double median(std::array<double, kProbe> v) {
        std::nth_element(v.begin(), v.begin() + kProbe / 2, v.end());
        return v[kProbe / 2];
    }
    bool enabled_;
    bool use_team_ = true;
    int left_ = 0;
    std::int64_t step_ = 0, next_probe_ = 0, period_ = kFirstPeriod;
    std::array<double, kProbe> serial_{}, team_{};
};

}  // namespace tomodem::dem
