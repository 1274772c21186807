#include "progress_bar.hpp"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <memory>
#include <string>

namespace tomodem::cli {

namespace {
thread_local ProgressCallback command_progress;
}  // namespace

void set_command_progress(ProgressCallback cb) { command_progress = std::move(cb); }

ProgressCallback terminal_progress() {
    if (command_progress) return command_progress;
    if (!isatty(STDERR_FILENO)) return {};
    struct State {
        std::chrono::steady_clock::time_point last{};
        std::string stage;
    };
    auto state = std::make_shared<State>();
    return [state](double f, std::string_view stage) {
        const auto now = std::chrono::steady_clock::now();
        const bool stage_changed = stage != state->stage;
        if (!stage_changed && f < 1.0 && now - state->last < std::chrono::milliseconds(100)) return true;
        state->last = now;
        if (stage_changed && !state->stage.empty()) std::fputc('\n', stderr);
        state->stage = std::string(stage);
        constexpr int width = 40;
        const int filled = static_cast<int>(f * width + 0.5);
        std::fprintf(stderr, "\r%-22.22s [%.*s%.*s] %3d%%", state->stage.c_str(), filled,
                     "########################################", width - filled,
                     "........................................", static_cast<int>(f * 100 + 0.5));
        if (f >= 1.0) {
            std::fputc('\n', stderr);
            state->stage.clear();
        }
        std::fflush(stderr);
        return true;
    };
}

}  // namespace tomodem::cli
