// One run at a time per output folder (issue 10, item 6).
//
// Files are written to a temporary name and renamed (io.hpp), so two runs that
// write the same FILE each leave one complete file. A FOLDER of outputs
// (simulate --out, phantom --out, sensitivity --out, segment --stages-out) is
// different: two runs into it would leave tomogram.tif of one and truth.csv of
// the other, each complete, together wrong. So a command takes the folder for
// the whole run with an exclusive flock(2) on DIR/.tomodem.lock; a second run
// is refused at once with an IoError naming the holder's pid and command:
//
//   const OutputFolderLock lock(out, "simulate");   // before the first write
//
// The lock holds in one process too (two ImageJ commands on one folder: each
// open() of the lock file is its own lock). It is released when the guard is
// destroyed, and by the kernel when the process dies, also of kill -9, so a
// stale DIR/.tomodem.lock never blocks anyone; the file is removed at release
// (and by the CLI's signal handler, tomodem/signal_cleanup.hpp).
// The folder (and missing parents) is created if needed; folders the lock
// created are removed again at release if the run left them empty, so a run
// refused on bad input leaves no output folder behind.
#pragma once

#include <string>
#include <vector>

#include "tomodem/signal_cleanup.hpp"

namespace tomodem {

class OutputFolderLock {
public:
    // Creates `dir` if missing and locks it for `command` (shown to a run that
    // is refused). Throws IoError if the folder cannot be created or the lock
    // is held by another run: "DIR: in use by another TomoDEM run (pid N,
    // phantom) since ...".
    OutputFolderLock(const std::string& dir, const std::string& command);
    ~OutputFolderLock();
    OutputFolderLock(const OutputFolderLock&) = delete;
    OutputFolderLock& operator=(const OutputFolderLock&) = delete;

    const std::string& lock_path() const { return lock_path_; }

private:
    std::string lock_path_;
    int fd_ = -1;
    std::vector<std::string> created_;  // folders this lock created, outermost first
    std::vector<PartialFileGuard> cleanup_;
};

}  // namespace tomodem
