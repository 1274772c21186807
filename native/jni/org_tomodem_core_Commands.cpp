// JNI for org.tomodem.core.Commands: runs one of the CLI's subcommands
// (native/cli/cmd_*.cpp) in-process, so every ImageJ command is the same code
// path as `./tomodem NAME ARGS...` and the plugin holds no math (ARCHITECTURE.md).
// Progress goes to the Java listener for the duration of the call; the
// per-thread override is cleared on every exit, also when the command throws,
// so a later CLI-style call on this thread never reports to a dead listener.
#include "org_tomodem_core_Commands.h"

#include <string>
#include <vector>

#include "command.hpp"
#include "jni_support.hpp"
#include "progress_bar.hpp"
#include "tomodem/error.hpp"

namespace {

using namespace tomodem;

// Clears this thread's command progress when the call ends, however it ends.
struct ProgressScope {
    explicit ProgressScope(ProgressCallback cb) { cli::set_command_progress(std::move(cb)); }
    ~ProgressScope() { cli::set_command_progress({}); }
    ProgressScope(const ProgressScope&) = delete;
    ProgressScope& operator=(const ProgressScope&) = delete;
};

std::vector<std::string> to_strings(JNIEnv* env, jobjectArray jargs) {
    std::vector<std::string> out;
    if (!jargs) return out;
    const jsize n = env->GetArrayLength(jargs);
    out.reserve(static_cast<std::size_t>(n));
    for (jsize i = 0; i < n; ++i) {
        auto s = static_cast<jstring>(env->GetObjectArrayElement(jargs, i));
        jni::check_java(env);
        const std::string what = "args[" + std::to_string(i) + "]";
        std::string v = jni::to_utf8(env, s, what.c_str());
        env->DeleteLocalRef(s);
        out.push_back(std::move(v));
    }
    return out;
}

}  // namespace

JNIEXPORT jint JNICALL Java_org_tomodem_core_Commands_nativeRun(JNIEnv* env, jclass, jstring jname,
                                                                 jobjectArray jargs, jobject listener) {
    return jni::guarded(env, [&]() -> jint {
        const std::string name = jni::to_utf8(env, jname, "command");
        const std::vector<std::string> args = to_strings(env, jargs);
        ProgressScope scope(jni::progress_callback(env, listener));
        return static_cast<jint>(cli::run_command(name, args));
    });
}

JNIEXPORT jobjectArray JNICALL Java_org_tomodem_core_Commands_nativeNames(JNIEnv* env, jclass) {
    return jni::guarded(env, [&]() -> jobjectArray {
        const auto& registry = cli::command_registry();
        jclass string_class = env->FindClass("java/lang/String");
        if (!string_class) throw jni::JavaPending{};
        jobjectArray out = env->NewObjectArray(static_cast<jsize>(registry.size()), string_class, nullptr);
        env->DeleteLocalRef(string_class);
        if (!out) throw jni::JavaPending{};
        jsize i = 0;
        for (const auto& entry : registry) {
            jstring s = jni::to_jstring(env, entry.first);
            env->SetObjectArrayElement(out, i++, s);
            env->DeleteLocalRef(s);
            jni::check_java(env);
        }
        return out;
    });
}

JNIEXPORT jstring JNICALL Java_org_tomodem_core_Commands_nativeUsage(JNIEnv* env, jclass, jstring jname) {
    return jni::guarded(env, [&]() -> jstring {
        const std::string name = jni::to_utf8(env, jname, "command");
        const auto it = cli::command_registry().find(name);
        if (it == cli::command_registry().end()) throw InvalidInput("unknown command '" + name + "'");
        return jni::to_jstring(env, it->second.usage);
    });
}
