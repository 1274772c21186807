// Interrupted and concurrent runs (issue 10, items 2 and 6): the CLI's signal
// handler removes the registered temporary files and empty new folders and
// dies of the same signal (tomodem/signal_cleanup.hpp); an output folder is
// held by one run at a time (tomodem/output_lock.hpp).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "tomodem/error.hpp"
#include "tomodem/io.hpp"
#include "tomodem/output_lock.hpp"
#include "tomodem/signal_cleanup.hpp"

namespace fs = std::filesystem;
using namespace tomodem;

namespace {

fs::path fresh_dir(const std::string& name) {
    const fs::path d = fs::temp_directory_path() / ("tomodem_rel_" + name + "_" + std::to_string(::getpid()));
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

void touch(const fs::path& p, const std::string& text = "x") { std::ofstream(p) << text; }

// Runs `body` in a child process; returns its wait status.
template <class F>
int in_child(F&& body) {
    const pid_t pid = ::fork();
    if (pid == 0) {
        body();
        ::_exit(0);
    }
    int status = 0;
    ::waitpid(pid, &status, 0);
    return status;
}

}  // namespace

TEST(SignalCleanup, GuardRegistersUntilReleasedOrDestroyed) {
    const int before = partial_files_registered();
    {
        PartialFileGuard a("/tmp/never_created_a");
        PartialFileGuard b("/tmp/never_created_b");
        EXPECT_EQ(partial_files_registered(), before + 2);
        a.release();
        EXPECT_FALSE(a.watching());
        EXPECT_EQ(partial_files_registered(), before + 1);
        PartialFileGuard c(std::move(b));  // moving keeps one registration
        EXPECT_FALSE(b.watching());
        EXPECT_TRUE(c.watching());
        EXPECT_EQ(partial_files_registered(), before + 1);
    }
    EXPECT_EQ(partial_files_registered(), before);
    PartialFileGuard too_long(std::string(kPartialFilePathMax, 'a'));  // skipped, not truncated
    EXPECT_FALSE(too_long.watching());
}

TEST(SignalCleanup, SigtermRemovesRegisteredFilesAndEmptyFoldersAndDiesOfTheSignal) {
    const fs::path d = fresh_dir("sigterm");
    const fs::path partial = d / "out.csv.partial.1", kept = d / "done.csv", released = d / "renamed.csv";
    const fs::path empty_new = d / "new_empty", full_new = d / "new_full";
    for (int sig : {SIGTERM, SIGINT, SIGHUP}) {
        touch(partial);
        touch(kept);
        touch(released);
        fs::create_directories(empty_new);
        fs::create_directories(full_new);
        touch(full_new / "final.csv");
        const int status = in_child([&] {
            install_partial_file_cleanup();
            PartialFileGuard p(partial.string());
            PartialFileGuard r(released.string());
            r.release();  // complete and renamed: must stay
            PartialFileGuard e(empty_new.string(), SignalCleanup::rmdir);
            PartialFileGuard f(full_new.string(), SignalCleanup::rmdir);
            ::raise(sig);
            ::_exit(3);  // not reached: the handler re-raises with the default action
        });
        ASSERT_TRUE(WIFSIGNALED(status)) << "signal " << sig << ": exited with " << WEXITSTATUS(status);
        EXPECT_EQ(WTERMSIG(status), sig);  // the shell then reports 128 + sig
        EXPECT_FALSE(fs::exists(partial)) << "signal " << sig;
        EXPECT_FALSE(fs::exists(empty_new)) << "signal " << sig;
        EXPECT_TRUE(fs::exists(full_new / "final.csv")) << "a folder with outputs is kept";
        EXPECT_TRUE(fs::exists(kept));
        EXPECT_TRUE(fs::exists(released));
    }
    fs::remove_all(d);
}

TEST(SignalCleanup, WithoutTheHandlerNothingIsRemoved) {
    // The JNI library never installs it: inside ImageJ a signal is the JVM's.
    const fs::path d = fresh_dir("nohandler");
    const fs::path partial = d / "x.partial.1";
    touch(partial);
    const int status = in_child([&] {
        ::signal(SIGTERM, SIG_DFL);
        PartialFileGuard p(partial.string());
        ::raise(SIGTERM);
    });
    ASSERT_TRUE(WIFSIGNALED(status));
    EXPECT_EQ(WTERMSIG(status), SIGTERM);
    EXPECT_TRUE(fs::exists(partial));
    fs::remove_all(d);
}

TEST(SignalCleanup, WriteFileAtomicRegistersItsTemporaryWhileFilling) {
    const fs::path d = fresh_dir("atomic");
    const int before = partial_files_registered();
    int during = -1;
    write_file_atomic((d / "a.txt").string(), [&](std::ostream& o) {
        during = partial_files_registered();
        o << "complete\n";
    });
    EXPECT_EQ(during, before + 1);
    EXPECT_EQ(partial_files_registered(), before);
    EXPECT_EQ(read_text_file((d / "a.txt").string()), "complete\n");
    // Killed while filling: the partial is gone, no file under the name.
    const int status = in_child([&] {
        install_partial_file_cleanup();
        write_file_atomic((d / "b.txt").string(), [&](std::ostream& o) {
            o << "half";
            o.flush();
            ::raise(SIGTERM);
        });
    });
    ASSERT_TRUE(WIFSIGNALED(status));
    EXPECT_EQ(WTERMSIG(status), SIGTERM);
    EXPECT_FALSE(fs::exists(d / "b.txt"));
    for (const auto& e : fs::directory_iterator(d)) EXPECT_EQ(e.path().filename(), "a.txt");
    fs::remove_all(d);
}

TEST(OutputFolderLock, SecondRunOnTheSameFolderIsRefusedNamingTheHolder) {
    const fs::path d = fresh_dir("lock");
    const std::string out = (d / "sim").string();
    {
        const OutputFolderLock first(out, "simulate");
        EXPECT_TRUE(fs::is_directory(out));
        EXPECT_TRUE(fs::exists(first.lock_path()));
        try {
            const OutputFolderLock second(out, "phantom");
            ADD_FAILURE() << "a second lock on " << out << " was granted";
        } catch (const IoError& e) {
            const std::string m = e.what();
            EXPECT_NE(m.find(out + ": in use by another TomoDEM run"), std::string::npos) << m;
            EXPECT_NE(m.find("pid " + std::to_string(::getpid())), std::string::npos) << m;
            EXPECT_NE(m.find("tomodem simulate"), std::string::npos) << m;
        }
        EXPECT_TRUE(fs::is_directory(out)) << "a refused run must not remove the holder's folder";
        touch(fs::path(out) / "final.csv");
    }
    EXPECT_FALSE(fs::exists(fs::path(out) / ".tomodem.lock")) << "released lock file is removed";
    EXPECT_TRUE(fs::exists(fs::path(out) / "final.csv"));
    const OutputFolderLock again(out, "simulate");  // free again
    fs::remove_all(d);
}

TEST(OutputFolderLock, AnotherProcessIsRefusedUntilTheHolderEnds) {
    const fs::path d = fresh_dir("lockproc");
    const std::string out = (d / "ph").string();
    int to_child[2], to_parent[2];
    ASSERT_EQ(::pipe(to_child), 0);
    ASSERT_EQ(::pipe(to_parent), 0);
    const pid_t pid = ::fork();
    if (pid == 0) {
        char c = 0;
        {
            const OutputFolderLock held(out, "phantom");
            (void)!::write(to_parent[1], "l", 1);
            (void)!::read(to_child[0], &c, 1);
        }
        ::_exit(0);
    }
    char c = 0;
    ASSERT_EQ(::read(to_parent[0], &c, 1), 1);
    try {
        const OutputFolderLock mine(out, "phantom");
        ADD_FAILURE() << "granted while pid " << pid << " holds it";
    } catch (const IoError& e) {
        EXPECT_NE(std::string(e.what()).find("pid " + std::to_string(pid) + ", tomodem phantom"), std::string::npos)
            << e.what();
    }
    (void)!::write(to_child[1], "q", 1);
    int status = 0;
    ::waitpid(pid, &status, 0);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
    EXPECT_FALSE(fs::exists(out)) << "the holder created it and left it empty: removed";
    EXPECT_NO_THROW(OutputFolderLock(out, "phantom"));
    fs::remove_all(d);
}

TEST(OutputFolderLock, KilledHolderLeavesNoLockBehind) {
    // kill -9 leaves DIR/.tomodem.lock, but the kernel dropped the flock: the
    // next run takes it.
    const fs::path d = fresh_dir("lockkill");
    const std::string out = (d / "sweep").string();
    fs::create_directories(out);
    const int status = in_child([&] {
        const OutputFolderLock held(out, "sensitivity");
        ::raise(SIGKILL);
    });
    ASSERT_TRUE(WIFSIGNALED(status));
    EXPECT_TRUE(fs::exists(fs::path(out) / ".tomodem.lock"));
    EXPECT_NO_THROW(OutputFolderLock(out, "sensitivity"));
    fs::remove_all(d);
}

TEST(OutputFolderLock, CreatesMissingFoldersAndRemovesThemIfLeftEmpty) {
    const fs::path d = fresh_dir("lockdirs");
    const fs::path out = d / "a" / "b" / "c";
    { const OutputFolderLock l(out.string(), "phantom"); EXPECT_TRUE(fs::is_directory(out)); }
    EXPECT_FALSE(fs::exists(d / "a")) << "every folder it created and left empty is removed";
    touch(d / "file");
    EXPECT_THROW(OutputFolderLock((d / "file").string(), "phantom"), IoError);
    EXPECT_THROW(OutputFolderLock((d / "file" / "sub").string(), "phantom"), IoError);
    fs::remove_all(d);
}
