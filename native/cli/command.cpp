#include "command.hpp"

#include <iostream>

#include "tomodem/error.hpp"

namespace tomodem::cli {

std::map<std::string, Command>& command_registry() {
    static std::map<std::string, Command> registry;
    return registry;
}

int run_command(const std::string& name, const std::vector<std::string>& argv) {
    const auto it = command_registry().find(name);
    if (it == command_registry().end()) throw InvalidInput("unknown command '" + name + "'");
    Args args(name, argv);
    if (args.help_requested()) {
        std::cout << it->second.usage << '\n';
        return 0;
    }
    return it->second.run(args);
}

}  // namespace tomodem::cli
