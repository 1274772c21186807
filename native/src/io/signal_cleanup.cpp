// The CLI's SIGTERM/SIGINT/SIGHUP handler: removes the temporary files and
// empty new folders of the runs in progress (tomodem/signal_cleanup.hpp), then
// dies of the same signal so the caller sees 128 + signal, as without it.
#include "tomodem/signal_cleanup.hpp"

#include <signal.h>
#include <unistd.h>

#include <cerrno>

namespace tomodem {

int remove_registered_partial_files() noexcept {
    const int saved_errno = errno;
    int removed = 0;
    // Files first, so that a folder holding only its run's partial files and
    // lock file is empty when its turn comes.
    for (int kind : {static_cast<int>(SignalCleanup::unlink), static_cast<int>(SignalCleanup::rmdir)}) {
        for (int i = kPartialFileSlots - 1; i >= 0; --i) {  // newest folders (nested deeper) tend to sit later
            auto& s = detail::partial_file_slots[i];
            int expected = detail::kSlotLive;
            if (!s.state.compare_exchange_strong(expected, detail::kSlotCleaning, std::memory_order_acq_rel)) continue;
            if (s.kind != kind) {  // the other pass's: give it back
                s.state.store(detail::kSlotLive, std::memory_order_release);
                continue;
            }
            const int rc = kind == static_cast<int>(SignalCleanup::rmdir) ? ::rmdir(s.path) : ::unlink(s.path);
            removed += rc == 0;
            // Left in kSlotCleaning: the process is ending, nobody may reuse it.
        }
    }
    errno = saved_errno;
    return removed;
}

namespace {

extern "C" void on_termination_signal(int sig) {
    remove_registered_partial_files();
    // SA_RESETHAND restored the default action; the signal is blocked while
    // this handler runs and is delivered, fatally, as soon as it returns.
    ::raise(sig);
}

}  // namespace

void install_partial_file_cleanup() {
    struct sigaction sa {};
    sa.sa_handler = on_termination_signal;
    sigemptyset(&sa.sa_mask);
    for (int sig : {SIGTERM, SIGINT, SIGHUP}) sigaddset(&sa.sa_mask, sig);  // one cleanup at a time
    sa.sa_flags = SA_RESETHAND;
    for (int sig : {SIGTERM, SIGINT, SIGHUP}) {
        struct sigaction old {};
        ::sigaction(sig, nullptr, &old);
        if (old.sa_handler == SIG_IGN) continue;  // started under nohup: keep ignoring it
        ::sigaction(sig, &sa, nullptr);
    }
}

}  // namespace tomodem
