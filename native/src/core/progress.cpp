#include "tomodem/progress.hpp"

#include <algorithm>
#include <string>

#include "tomodem/error.hpp"

namespace tomodem {

void Progress::report(double f) const {
    if (!cb_) return;
    f = std::clamp(f, 0.0, 1.0);
    if (!cb_(from_ + (to_ - from_) * f, stage_)) {
        throw Cancelled("cancelled by the user during " + std::string(stage_.empty() ? "work" : stage_));
    }
}

Progress Progress::sub(double a, double b, std::string_view stage) const {
    const double w = to_ - from_;
    return Progress(cb_, stage.empty() ? stage_ : stage, from_ + w * a, from_ + w * b);
}

}  // namespace tomodem
