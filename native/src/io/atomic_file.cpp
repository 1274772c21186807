// Atomic file output: every writer of the contract goes through here, so an
// interrupted run never leaves a truncated file under the requested name. The
// temporary name is registered with the CLI's signal handler while it exists
// (tomodem/signal_cleanup.hpp), so SIGTERM or Ctrl-C leaves no partial file.
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "tomodem/error.hpp"
#include "tomodem/io.hpp"
#include "tomodem/signal_cleanup.hpp"

namespace tomodem {

namespace {

std::string partial_name(const std::string& path) {
    return path + ".partial." + std::to_string(::getpid());
}

}  // namespace

void write_file_atomic(const std::string& path, const std::function<void(std::ostream&)>& fill) {
    const std::string tmp = partial_name(path);
    const PartialFileGuard guard(tmp);  // before the file exists: no window where a kill leaves it
    {
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        if (!out) throw IoError("cannot write " + path + ": " + std::strerror(errno));
        try {
            fill(out);
        } catch (...) {
            out.close();
            std::remove(tmp.c_str());
            throw;
        }
        out.flush();
        if (!out) {
            out.close();
            std::remove(tmp.c_str());
            throw IoError("cannot write " + path + " (disk full?)");
        }
    }
    std::error_code ec;
    std::filesystem::rename(tmp, path, ec);
    if (ec) {
        std::remove(tmp.c_str());
        throw IoError("cannot write " + path + ": " + ec.message());
    }
}

void write_file_atomic(const std::string& path, const std::string& content) {
    write_file_atomic(path, [&](std::ostream& o) { o.write(content.data(), static_cast<std::streamsize>(content.size())); });
}

std::string read_text_file(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        if (std::filesystem::is_directory(path)) throw InvalidInput(path + ": is a folder, not a file");
        throw IoError("cannot read " + path + ": " + std::strerror(errno));
    }
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

}  // namespace tomodem
