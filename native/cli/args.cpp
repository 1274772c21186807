#include "args.hpp"

#include <charconv>
#include <cmath>
#include <cstdlib>

#include "tomodem/error.hpp"

namespace tomodem::cli {

double parse_number(const std::string& text, const std::string& what) {
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    if (text.empty() || end != text.c_str() + text.size() || !std::isfinite(v)) {
        throw InvalidInput(what + ": '" + text + "' is not a finite number");
    }
    return v;
}

long long parse_integer(const std::string& text, const std::string& what) {
    long long v = 0;
    const auto* b = text.data();
    const auto* e = text.data() + text.size();
    auto [p, ec] = std::from_chars(b, e, v);
    if (text.empty() || ec != std::errc() || p != e) {
        throw InvalidInput(what + ": '" + text + "' is not an integer");
    }
    return v;
}

Args::Args(std::string command, std::vector<std::string> argv) : command_(std::move(command)) {
    for (std::size_t i = 0; i < argv.size(); ++i) {
        const std::string& a = argv[i];
        if (a == "-h" || a == "--help") {
            help_ = true;
        } else if (a.rfind("--", 0) == 0 && a.size() > 2) {
            std::string key = a.substr(2);
            std::optional<std::string> value;
            if (const auto eq = key.find('='); eq != std::string::npos) {
                value = key.substr(eq + 1);
                key = key.substr(0, eq);
            } else if (i + 1 < argv.size() &&
                       (argv[i + 1].rfind("--", 0) != 0 || argv[i + 1].size() == 2)) {
                value = argv[++i];
            }
            options_.emplace_back(key, value);
        } else {
            positionals_.push_back(a);
        }
    }
}

std::string Args::positional(std::size_t n, const std::string& what) {
    if (n >= positionals_.size()) {
        throw InvalidInput(command_ + ": missing " + what + " (see tomodem " + command_ + " --help)");
    }
    return positionals_[n];
}

std::optional<std::string> Args::option(const std::string& name) {
    used_.insert(name);
    std::optional<std::string> found;
    for (const auto& [k, v] : options_) {
        if (k != name) continue;
        if (!v) throw InvalidInput(command_ + ": option --" + name + " needs a value");
        found = v;
    }
    return found;
}

std::string Args::required(const std::string& name) {
    auto v = option(name);
    if (!v) throw InvalidInput(command_ + ": option --" + name + " is required (see tomodem " + command_ + " --help)");
    return *v;
}

bool Args::flag(const std::string& name) {
    used_.insert(name);
    for (const auto& [k, v] : options_) {
        if (k != name) continue;
        if (v) throw InvalidInput(command_ + ": option --" + name + " takes no value, got '" + *v + "'");
        return true;
    }
    return false;
}

std::optional<double> Args::number(const std::string& name) {
    auto v = option(name);
    if (!v) return std::nullopt;
    return parse_number(*v, "--" + name);
}

double Args::number(const std::string& name, double fallback) { return number(name).value_or(fallback); }

std::optional<long long> Args::integer(const std::string& name) {
    auto v = option(name);
    if (!v) return std::nullopt;
    return parse_integer(*v, "--" + name);
}

long long Args::integer(const std::string& name, long long fallback) { return integer(name).value_or(fallback); }

std::optional<std::array<double, 3>> Args::triple(const std::string& name) {
    auto v = option(name);
    if (!v) return std::nullopt;
    std::vector<double> parts;
    std::size_t start = 0;
    while (true) {
        const auto comma = v->find(',', start);
        parts.push_back(parse_number(v->substr(start, comma - start), "--" + name));
        if (comma == std::string::npos) break;
        start = comma + 1;
    }
    if (parts.size() == 1) return std::array<double, 3>{parts[0], parts[0], parts[0]};
    if (parts.size() == 3) return std::array<double, 3>{parts[0], parts[1], parts[2]};
    throw InvalidInput("--" + name + ": '" + *v + "' must be one value or three comma-separated values");
}

void Args::finish(std::size_t max_positionals) const {
    for (const auto& [k, v] : options_) {
        if (!used_.count(k)) throw InvalidInput(command_ + ": unknown option --" + k + " (see tomodem " + command_ + " --help)");
    }
    if (positionals_.size() > max_positionals) {
        throw InvalidInput(command_ + ": unexpected argument '" + positionals_[max_positionals] + "'");
    }
}

}  // namespace tomodem::cli
