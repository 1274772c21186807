// The JNI guard and the conversions every native/jni/*.cpp uses.
//
// A C++ exception that escapes a JNI function calls std::terminate and kills the
// JVM, and with it a person's unsaved work, so every entry point runs its body
// inside guarded(), which turns the exception into a pending Java exception:
//   tomodem::InvalidInput  -> java.lang.IllegalArgumentException
//   tomodem::Cancelled     -> org.tomodem.core.CancelledException
//   std::bad_alloc         -> java.lang.OutOfMemoryError
//   tomodem::IoError, NotConverged, ResourceLimit, other tomodem::Error
//                          -> org.tomodem.core.NativeException (kind io, not_converged, ...)
//   any other exception    -> org.tomodem.core.NativeException (kind internal)
//
//   JNIEXPORT jstring JNICALL Java_..._nativeVersion(JNIEnv* env, jclass) {
//       return tomodem::jni::guarded(env, [&] { return to_jstring(env, tomodem::version()); });
//   }
#pragma once

#include <jni.h>

#include <string>
#include <type_traits>

#include "tomodem/progress.hpp"

namespace tomodem::jni {

// Thrown by C++ code below an entry point when a Java exception is already
// pending (a failed JNI call, a listener that threw): it unwinds the C++ stack
// and the guard leaves the Java exception as it is.
struct JavaPending {};

// Makes the exception being handled (inside a catch block) the pending Java
// exception, unless one is pending already.
void translate_current_exception(JNIEnv* env) noexcept;

template <class F>
auto guarded(JNIEnv* env, F&& body) noexcept -> decltype(body()) {
    using R = decltype(body());
    try {
        return body();
    } catch (...) {
        translate_current_exception(env);
    }
    if constexpr (!std::is_void_v<R>) return R{};
}

// Throws JavaPending if a Java exception is pending.
void check_java(JNIEnv* env);

// Java string -> UTF-8; a null string is an InvalidInput naming `what`.
std::string to_utf8(JNIEnv* env, jstring s, const char* what);

// UTF-8 (invalid bytes become U+FFFD) -> Java string.
jstring to_jstring(JNIEnv* env, const std::string& s);

// Adapts an org.tomodem.core.ProgressListener (may be null) to the core's
// callback. Only the calling thread talks to Java (a JNIEnv belongs to one
// thread); calls are thinned to a change of stage, the end, or 1/1000 of
// progress. A listener that throws makes the callback throw JavaPending.
ProgressCallback progress_callback(JNIEnv* env, jobject listener);

}  // namespace tomodem::jni
