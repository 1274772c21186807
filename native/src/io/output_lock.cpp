// DIR/.tomodem.lock: one run at a time per output folder (tomodem/output_lock.hpp).
#include "tomodem/output_lock.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>
#include <filesystem>

#include "tomodem/error.hpp"

namespace tomodem {

namespace fs = std::filesystem;

namespace {

std::string errno_text() { return std::strerror(errno); }

// What the holder wrote into the lock file: "pid N, COMMAND, since TIME".
std::string read_holder(int fd) {
    char buf[512];
    const ssize_t n = ::pread(fd, buf, sizeof buf - 1, 0);
    if (n <= 0) return "";
    std::string s(buf, static_cast<std::size_t>(n));
    while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
    return s;
}

std::string utc_now() {
    const std::time_t t = std::time(nullptr);
    std::tm tm{};
    gmtime_r(&t, &tm);
    char buf[32];
    std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M:%S UTC", &tm);
    return buf;
}

}  // namespace

OutputFolderLock::OutputFolderLock(const std::string& dir, const std::string& command) {
    if (dir.empty()) throw InvalidInput(command + ": --out: empty folder name");
    // Create the missing folders one by one, remembering which are ours.
    std::vector<fs::path> missing;
    for (fs::path p = fs::path(dir).lexically_normal(); !p.empty(); p = p.parent_path()) {
        std::error_code ec;
        if (fs::exists(fs::symlink_status(p, ec)) || p == p.root_path()) break;
        missing.push_back(p);
        if (p == p.parent_path()) break;
    }
    for (auto it = missing.rbegin(); it != missing.rend(); ++it) {
        cleanup_.emplace_back(it->string(), SignalCleanup::rmdir);  // registered before it exists
        if (::mkdir(it->c_str(), 0777) != 0 && errno != EEXIST) {
            const std::string why = errno_text();
            for (auto c = created_.rbegin(); c != created_.rend(); ++c) ::rmdir(c->c_str());
            throw IoError("cannot create folder " + it->string() + ": " + why);
        }
        created_.push_back(it->string());
    }
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) {
        throw IoError(dir + ": is not a folder (" + command + " writes its outputs into a folder)");
    }

    lock_path_ = (fs::path(dir) / ".tomodem.lock").string();
    cleanup_.emplace_back(lock_path_, SignalCleanup::unlink);
    auto undo = [&] {
        for (auto c = created_.rbegin(); c != created_.rend(); ++c) ::rmdir(c->c_str());
    };
    for (int attempt = 0;; ++attempt) {
        fd_ = ::open(lock_path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
        if (fd_ < 0) {
            const std::string why = errno_text();
            undo();
            throw IoError("cannot write " + lock_path_ + ": " + why);
        }
        if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
            const int err = errno;
            std::string holder = read_holder(fd_);
            // The holder writes its note just after taking the lock: give it a moment.
            for (int i = 0; i < 50 && holder.empty() && err == EWOULDBLOCK; ++i) {
                ::usleep(10000);
                holder = read_holder(fd_);
            }
            ::close(fd_);
            fd_ = -1;
            cleanup_.back().release();  // the lock file is the holder's, not ours to remove
            undo();
            if (err == EWOULDBLOCK) {
                throw IoError(dir + ": in use by another TomoDEM run (" +
                              (holder.empty() ? std::string("starting") : holder) +
                              ") writing into this folder; wait for it to end or choose another --out");
            }
            throw IoError("cannot lock " + lock_path_ + ": " + std::strerror(err));
        }
        // The holder before us unlinks the file at release: if the name now
        // points to another file (or none), our lock is on a dead inode.
        struct stat held {}, named {};
        if (::fstat(fd_, &held) == 0 && ::stat(lock_path_.c_str(), &named) == 0 && held.st_dev == named.st_dev &&
            held.st_ino == named.st_ino) {
            break;
        }
        ::close(fd_);
        fd_ = -1;
        if (attempt > 100) {
            undo();
            throw IoError("cannot lock " + lock_path_ + ": the lock file keeps being replaced");
        }
    }
    const std::string me =
        "pid " + std::to_string(::getpid()) + ", tomodem " + command + ", since " + utc_now() + "\n";
    if (::ftruncate(fd_, 0) != 0 || ::pwrite(fd_, me.data(), me.size(), 0) != static_cast<ssize_t>(me.size())) {
        // The lock holds without the note; a refused run then says "starting".
    }
}

OutputFolderLock::~OutputFolderLock() {
    if (fd_ >= 0) {
        ::unlink(lock_path_.c_str());  // while still held: a waiter re-checks the name (see above)
        ::close(fd_);
    }
    for (auto c = created_.rbegin(); c != created_.rend(); ++c) ::rmdir(c->c_str());  // only if left empty
}

}  // namespace tomodem
