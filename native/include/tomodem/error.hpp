// Typed errors of the TomoDEM core. The core never exits, aborts or asserts on
// user data: it throws one of these, and the CLI prints the message on one line
// while the JNI guard turns it into the matching Java exception
// (InvalidInput -> IllegalArgumentException, std::bad_alloc -> OutOfMemoryError,
// everything else -> org.tomodem.core.NativeException).
#pragma once

#include <stdexcept>
#include <string>

namespace tomodem {

// Base of every error the core raises on purpose.
class Error : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

// The caller's data or arguments are wrong: a bad file, value, key or option.
// The message names the file, line, key or value.
class InvalidInput : public Error {
public:
    using Error::Error;
};

// A file could not be read or written (missing, permission, disk full).
class IoError : public Error {
public:
    using Error::Error;
};

// An iterative method did not reach its tolerance.
class NotConverged : public Error {
public:
    using Error::Error;
};

// A step would need more memory than the machine has; the message says how much
// and which option makes it fit.
class ResourceLimit : public Error {
public:
    using Error::Error;
};

// The user cancelled long work through the progress callback.
class Cancelled : public Error {
public:
    using Error::Error;
};

// Switches GSL's abort-on-error handler off; GSL status codes are then turned
// into exceptions by check_gsl(). Called by the CLI and in JNI_OnLoad.
void install_error_handlers();

// Throws NotConverged / InvalidInput for a non-zero GSL status.
void check_gsl(int status, const std::string& what);

}  // namespace tomodem
