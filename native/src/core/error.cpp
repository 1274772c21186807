#include "tomodem/error.hpp"

#include <gsl/gsl_errno.h>

namespace tomodem {

void install_error_handlers() {
    // GSL's default handler calls abort(), which would kill the JVM hosting us.
    gsl_set_error_handler_off();
}

void check_gsl(int status, const std::string& what) {
    if (status == GSL_SUCCESS) return;
    const std::string msg = what + ": " + gsl_strerror(status);
    switch (status) {
        case GSL_EDOM:
        case GSL_EINVAL:
        case GSL_EBADLEN:
        case GSL_ENOTSQR:
            throw InvalidInput(msg);
        case GSL_ENOMEM:
            throw std::bad_alloc();
        default:
            throw NotConverged(msg);
    }
}

}  // namespace tomodem
