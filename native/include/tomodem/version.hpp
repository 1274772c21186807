// Version of TomoDEM and of the libraries it was built with.
#pragma once

#include <string>

namespace tomodem {

std::string version();               // "0.1.0"
std::string library_versions();      // one line per library: "Eigen 3.4.0"
}  // namespace tomodem
