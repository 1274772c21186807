// Temporary files removed when the CLI is killed by SIGTERM, SIGINT or SIGHUP.
//
// Every writer of an output first writes "<path>.partial.<pid>" and renames it
// when complete (io.hpp, volume.hpp), so a killed run never leaves a truncated
// file under the requested name; this registry makes a polite kill (Ctrl-C, a
// job scheduler's SIGTERM) leave no partial file either. A writer registers its
// temporary name before creating it and releases it after the rename:
//
//   PartialFileGuard guard(tmp);            // before open()
//   ... write tmp, rename(tmp, path) ...
//   guard.release();                        // or let the guard go out of scope
//
// The registry is a fixed array of slots, written with atomics only, so the
// signal handler (install_partial_file_cleanup(), called only by the CLI's main:
// inside ImageJ the JVM owns the signals) can walk it with async-signal-safe
// calls: it unlinks every registered file, removes every registered folder that
// is empty by then, and re-raises the signal with its default action, so the
// exit status stays 128 + signal. Registering is lock-free and costs a few
// atomic operations; it is header-only so that every concern (volume's TIFF and
// raw writers, io's write_file_atomic) can use it without a link dependency.
// With all slots taken (more than kPartialFileSlots files being written at
// once) a file is simply not registered: a kill may then leave it behind, as
// kill -9 always can.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstring>
#include <string>

namespace tomodem {

// What the signal handler does with a registered path.
enum class SignalCleanup : int {
    unlink = 1,  // a temporary file (or a lock file): unlink() it
    rmdir = 2,   // a folder this run created: rmdir() it, which only succeeds if it is empty
};

inline constexpr int kPartialFileSlots = 128;
inline constexpr std::size_t kPartialFilePathMax = 4096;

namespace detail {

// Slot states. A writer claims a free slot (free -> claimed), copies the path and
// publishes it (claimed -> live); release is live -> free. The handler takes a
// live slot (live -> cleaning) before it reads the path, so a writer that
// releases and re-claims the slot meanwhile cannot change the path under it.
enum : int { kSlotFree = 0, kSlotClaimed = 1, kSlotLive = 2, kSlotCleaning = 3 };

struct PartialFileSlot {
    std::atomic<int> state{kSlotFree};
    int kind = 0;
    char path[kPartialFilePathMax] = {};
};

// Constant-initialised (zero) before any code runs, one instance per program.
inline PartialFileSlot partial_file_slots[kPartialFileSlots];

static_assert(std::atomic<int>::is_always_lock_free, "the signal handler needs lock-free atomics");

}  // namespace detail

// Registers `path` for removal on SIGTERM/SIGINT/SIGHUP while the guard lives.
class PartialFileGuard {
public:
    PartialFileGuard() = default;
    explicit PartialFileGuard(const std::string& path, SignalCleanup kind = SignalCleanup::unlink) noexcept {
        watch(path, kind);
    }
    ~PartialFileGuard() { release(); }
    PartialFileGuard(const PartialFileGuard&) = delete;
    PartialFileGuard& operator=(const PartialFileGuard&) = delete;
    PartialFileGuard(PartialFileGuard&& o) noexcept : slot_(o.slot_) { o.slot_ = -1; }
    PartialFileGuard& operator=(PartialFileGuard&& o) noexcept {
        if (this != &o) {
            release();
            slot_ = o.slot_;
            o.slot_ = -1;
        }
        return *this;
    }

    // Registers `path` (releasing what this guard held before). Best effort:
    // a path longer than kPartialFilePathMax - 1 or a full registry is skipped.
    void watch(const std::string& path, SignalCleanup kind = SignalCleanup::unlink) noexcept {
        release();
        if (path.empty() || path.size() >= kPartialFilePathMax) return;
        for (int i = 0; i < kPartialFileSlots; ++i) {
            auto& s = detail::partial_file_slots[i];
            int expected = detail::kSlotFree;
            if (!s.state.compare_exchange_strong(expected, detail::kSlotClaimed, std::memory_order_acquire)) continue;
            std::memcpy(s.path, path.c_str(), path.size() + 1);
            s.kind = static_cast<int>(kind);
            s.state.store(detail::kSlotLive, std::memory_order_release);
            slot_ = i;
            return;
        }
    }

    // Stops watching (the file is complete and renamed, or removed already).
    void release() noexcept {
        if (slot_ < 0) return;
        int expected = detail::kSlotLive;
        // Fails only while the signal handler cleans this slot: the process is
        // ending then, and the slot stays the handler's.
        detail::partial_file_slots[slot_].state.compare_exchange_strong(expected, detail::kSlotFree,
                                                                        std::memory_order_acq_rel);
        slot_ = -1;
    }

    bool watching() const noexcept { return slot_ >= 0; }

private:
    int slot_ = -1;
};

// Number of paths registered now (for tests and diagnostics).
inline int partial_files_registered() noexcept {
    int n = 0;
    for (const auto& s : detail::partial_file_slots) n += s.state.load(std::memory_order_acquire) == detail::kSlotLive;
    return n;
}

// Removes every registered file, then every registered folder that is empty;
// async-signal-safe (atomics, unlink, rmdir). Returns how many paths it removed.
int remove_registered_partial_files() noexcept;

// Installs the SIGTERM, SIGINT and SIGHUP handler that calls
// remove_registered_partial_files() and re-raises the signal with its default
// action. For the CLI's main() only, never for the JNI library: inside ImageJ
// the JVM owns these signals (its shutdown hooks run on SIGTERM).
void install_partial_file_cleanup();

}  // namespace tomodem
