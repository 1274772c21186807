// Include Eigen through this header only: it makes Eigen's assertions throw
// tomodem::Error instead of aborting, so a bad matrix size from user data can
// never kill the JVM that hosts the core.
#pragma once

#include "tomodem/error.hpp"

#ifndef eigen_assert
#define eigen_assert(x)                                                      \
    do {                                                                     \
        if (!(x)) throw ::tomodem::Error("internal check failed in Eigen: " #x); \
    } while (false)
#endif
#include <Eigen/Core>
#include <Eigen/Dense>
