// JNI for org.tomodem.core.NativeDiagnostics: functions that only throw, and a
// counter that reports progress, so tests (and a user chasing a broken
// install) can prove that every C++ error crosses into Java with its message,
// that GSL no longer aborts and Eigen's checks throw, and that a progress
// listener can cancel native work.
#include "org_tomodem_core_NativeDiagnostics.h"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_sf_log.h>

#include <new>
#include <stdexcept>
#include <string>

#include "jni_support.hpp"
#include "tomodem/eigen.hpp"
#include "tomodem/error.hpp"
#include "tomodem/progress.hpp"

namespace {

using namespace tomodem;

// A product of mismatched sizes; Eigen's size check must throw, not abort.
// The sizes come from the caller so the compiler cannot see the mismatch.
double mismatched_product(int rows_b) {
    Eigen::MatrixXd a = Eigen::MatrixXd::Ones(2, 3);
    Eigen::MatrixXd b = Eigen::MatrixXd::Ones(rows_b, 2);
    Eigen::MatrixXd c = a * b;
    return c.sum();
}

[[noreturn]] void raise(const std::string& kind, const std::string& message) {
    if (kind == "invalid_input") throw InvalidInput(message);
    if (kind == "io") throw IoError(message);
    if (kind == "not_converged") throw NotConverged(message);
    if (kind == "resource_limit") throw ResourceLimit(message);
    if (kind == "cancelled") throw Cancelled(message);
    if (kind == "bad_alloc") throw std::bad_alloc();
    if (kind == "std") throw std::runtime_error(message);
    if (kind == "unknown") throw 42;
    if (kind == "gsl_domain") {
        // log(-1) is a domain error; with GSL's default handler this aborts.
        gsl_sf_result r;
        check_gsl(gsl_sf_log_e(-1.0, &r), message);
        throw std::logic_error("GSL accepted log(-1)");
    }
    if (kind == "eigen_assert") {
        mismatched_product(static_cast<int>(message.size() % 2) + 4);
        throw std::logic_error("Eigen multiplied a 2x3 by a 4x2 matrix without complaint");
    }
    throw InvalidInput("kind: unknown '" + kind + "'");
}

}  // namespace

JNIEXPORT void JNICALL Java_org_tomodem_core_NativeDiagnostics_nativeRaise(JNIEnv* env, jclass, jstring jkind,
                                                                          jstring jmessage) {
    jni::guarded(env, [&] { raise(jni::to_utf8(env, jkind, "kind"), jni::to_utf8(env, jmessage, "message")); });
}

JNIEXPORT jlong JNICALL Java_org_tomodem_core_NativeDiagnostics_nativeCountSteps(JNIEnv* env, jclass, jlong steps,
                                                                                jstring jstage, jobject listener) {
    return jni::guarded(env, [&]() -> jlong {
        const std::string stage = jni::to_utf8(env, jstage, "stage");
        if (steps < 1) throw InvalidInput("steps: " + std::to_string(steps) + " is not positive");
        const Progress progress(jni::progress_callback(env, listener), stage);
        jlong done = 0;
        progress.report(0.0);
        for (jlong i = 0; i < steps; ++i) {
            ++done;
            progress.report(static_cast<double>(done) / static_cast<double>(steps));
        }
        return done;
    });
}
