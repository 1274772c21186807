#include "tomodem/version.hpp"

#include <Eigen/Core>
#include <gsl/gsl_version.h>
#include <nlohmann/json.hpp>
#include <tiffvers.h>

#include <sstream>

#ifndef TOMODEM_VERSION
#define TOMODEM_VERSION "0.0.0"
#endif

namespace tomodem {

namespace {
// "LIBTIFF, Version 4.5.0\nCopyright..." -> "4.5.0"
std::string tiff_version() {
    std::string s = TIFFLIB_VERSION_STR;
    const auto at = s.find("Version ");
    if (at == std::string::npos) return s;
    const auto end = s.find('\n', at);
    return s.substr(at + 8, end == std::string::npos ? std::string::npos : end - at - 8);
}
}  // namespace

std::string version() { return TOMODEM_VERSION; }

std::string library_versions() {
    std::ostringstream s;
    s << "Eigen " << EIGEN_WORLD_VERSION << '.' << EIGEN_MAJOR_VERSION << '.' << EIGEN_MINOR_VERSION << '\n'
      << "GSL " << GSL_VERSION << " (static)\n"
      << "libtiff " << tiff_version() << '\n'
      << "nlohmann/json " << NLOHMANN_JSON_VERSION_MAJOR << '.' << NLOHMANN_JSON_VERSION_MINOR << '.'
      << NLOHMANN_JSON_VERSION_PATCH << '\n'
#ifdef _OPENMP
      << "OpenMP " << _OPENMP << '\n'
#endif
      << "compiler " << __VERSION__;
    return s.str();
}

}  // namespace tomodem
