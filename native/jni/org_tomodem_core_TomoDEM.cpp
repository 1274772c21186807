// JNI for org.tomodem.core.TomoDEM: versions of the core and its libraries.
#include "org_tomodem_core_TomoDEM.h"

#include "jni_support.hpp"
#include "tomodem/version.hpp"

using tomodem::jni::guarded;
using tomodem::jni::to_jstring;

JNIEXPORT jstring JNICALL Java_org_tomodem_core_TomoDEM_nativeVersion(JNIEnv* env, jclass) {
    return guarded(env, [&] { return to_jstring(env, tomodem::version()); });
}

JNIEXPORT jstring JNICALL Java_org_tomodem_core_TomoDEM_nativeLibraryVersions(JNIEnv* env, jclass) {
    return guarded(env, [&] { return to_jstring(env, tomodem::library_versions()); });
}
