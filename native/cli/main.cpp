// tomodem: the command line of the TomoDEM core. Subcommands live in
// cmd_<name>.cpp; this file dispatches and turns every error into one line on
// stderr and a non-zero exit (2 for bad input, 1 for everything else).
// SIGTERM, SIGINT (Ctrl-C) and SIGHUP remove the temporary files of the outputs
// being written before the process dies of the signal (exit 128 + signal); only
// here, not in the JNI library, where the JVM owns the signals.
#include <cstdio>
#include <exception>
#include <iostream>
#include <new>

#include "allocator_tuning.hpp"
#include "command.hpp"
#include "tomodem/error.hpp"
#include "tomodem/signal_cleanup.hpp"
#include "tomodem/version.hpp"

namespace tomodem::cli {

namespace {

void print_overview() {
    std::cout << "tomodem " << version()
              << ": bead detection in tomographs, container fit and DEM replay\n\n"
                 "usage: tomodem COMMAND [ARGS] [--help]\n\ncommands:\n";
    for (const auto& [name, c] : command_registry()) {
        std::printf("  %-16s %s\n", name.c_str(), c.summary.c_str());
    }
    std::cout << "\n`tomodem COMMAND --help` describes each command.\n";
}

}  // namespace
}  // namespace tomodem::cli

int main(int argc, char** argv) {
    using namespace tomodem;
    using namespace tomodem::cli;
    tune_allocator(argv);
    install_error_handlers();
    install_partial_file_cleanup();
    std::ios::sync_with_stdio(true);
    if (argc < 2 || std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h" ||
        std::string(argv[1]) == "help") {
        print_overview();
        return argc < 2 ? 2 : 0;
    }
    const std::string name = argv[1];
    if (name == "--version") {
        std::cout << "TomoDEM " << version() << '\n' << library_versions() << '\n';
        return 0;
    }
    if (!command_registry().count(name)) {
        std::cerr << "tomodem: unknown command '" << name << "' (tomodem --help lists them)\n";
        return 2;
    }
    try {
        return run_command(name, std::vector<std::string>(argv + 2, argv + argc));
    } catch (const InvalidInput& e) {
        std::cerr << "tomodem " << name << ": error: " << e.what() << '\n';
        return 2;
    } catch (const Cancelled& e) {
        std::cerr << "tomodem " << name << ": " << e.what() << '\n';
        return 130;
    } catch (const std::bad_alloc&) {
        std::cerr << "tomodem " << name << ": error: out of memory (try --downsample or a smaller slab)\n";
        return 1;
    } catch (const std::exception& e) {
        std::cerr << "tomodem " << name << ": error: " << e.what() << '\n';
        return 1;
    }
}
