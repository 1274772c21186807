// One progress/cancel callback type for all long work in the core.
// The CLI draws it on stderr, the JNI bridge forwards it to ImageJ's progress
// bar; returning false from the callback asks the work to stop, which it does
// by throwing tomodem::Cancelled at the next check.
#pragma once

#include <functional>
#include <string_view>

namespace tomodem {

// fraction in [0, 1]; stage names the step ("distance map", "settle", ...).
// Return true to go on, false to cancel.
using ProgressCallback = std::function<bool(double fraction, std::string_view stage)>;

// Reports through an optional callback; thread-safe reporting is the caller's
// job (report from one thread only).
class Progress {
public:
    Progress() = default;
    Progress(ProgressCallback cb, std::string_view stage, double from = 0.0, double to = 1.0)
        : cb_(std::move(cb)), stage_(stage), from_(from), to_(to) {}

    // Reports local fraction f in [0,1] of this stage; throws Cancelled if asked.
    void report(double f) const;

    // A sub-range [a, b] of this stage's range, for nested steps.
    Progress sub(double a, double b, std::string_view stage = {}) const;

    const ProgressCallback& callback() const { return cb_; }

private:
    ProgressCallback cb_;
    std::string_view stage_;
    double from_ = 0.0, to_ = 1.0;
};

}  // namespace tomodem
