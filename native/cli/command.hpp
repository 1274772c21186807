// Subcommands of the `tomodem` CLI. Each cmd_<name>.cpp defines one command and
// registers it with a static CommandRegistration, so adding a command touches
// no other file. main.cpp dispatches, prints --help and turns exceptions into
// one-line messages with a non-zero exit.
#pragma once

#include <functional>
#include <map>
#include <string>
#include <vector>

#include "args.hpp"

namespace tomodem::cli {

struct Command {
    std::string name;
    std::string summary;  // one line for `tomodem --help`
    std::string usage;    // full --help text (options and what is written)
    std::function<int(Args&)> run;
};

std::map<std::string, Command>& command_registry();

// Runs one command in-process: the CLI's main() and the JNI bridge both come
// here. Errors propagate as tomodem exceptions (the caller reports them);
// --help prints the usage to stdout and returns 0.
int run_command(const std::string& name, const std::vector<std::string>& args);

struct CommandRegistration {
    explicit CommandRegistration(Command c) {
        auto name = c.name;
        command_registry().emplace(std::move(name), std::move(c));
    }
};

}  // namespace tomodem::cli
