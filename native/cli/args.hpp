// A small argument parser for the CLI: positionals and --key value / --flag.
// Every accessor names the option in its error, and finish() refuses options
// the command did not read, so a typo is an error rather than silently ignored.
#pragma once

#include <array>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace tomodem::cli {

class Args {
public:
    Args(std::string command, std::vector<std::string> argv);

    bool help_requested() const { return help_; }

    // The n-th positional argument (0-based); throws InvalidInput naming `what`.
    std::string positional(std::size_t n, const std::string& what);
    std::size_t positional_count() const { return positionals_.size(); }

    std::optional<std::string> option(const std::string& name);
    std::string required(const std::string& name);
    bool flag(const std::string& name);
    std::optional<double> number(const std::string& name);
    double number(const std::string& name, double fallback);
    std::optional<long long> integer(const std::string& name);
    long long integer(const std::string& name, long long fallback);
    // "S" or "SX,SY,SZ" -> three values.
    std::optional<std::array<double, 3>> triple(const std::string& name);

    // Throws InvalidInput for any option or positional not consumed.
    void finish(std::size_t max_positionals) const;

    const std::string& command() const { return command_; }

private:
    std::string command_;
    std::vector<std::string> positionals_;
    std::vector<std::pair<std::string, std::optional<std::string>>> options_;
    std::set<std::string> used_;
    bool help_ = false;
};

double parse_number(const std::string& text, const std::string& what);
long long parse_integer(const std::string& text, const std::string& what);

}  // namespace tomodem::cli
