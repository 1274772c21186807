// The JNI guard, string conversions, the progress adapter and JNI_OnLoad.
#include "jni_support.hpp"

#include <cmath>
#include <memory>
#include <new>
#include <string_view>
#include <thread>
#include <vector>

#include "tomodem/error.hpp"

namespace tomodem::jni {

namespace {

// Builds and throws `cls` through its constructor `sig` taking one or two strings
// (NewObject, not ThrowNew: ThrowNew wants modified UTF-8, our messages are UTF-8).
void throw_object(JNIEnv* env, const char* cls_name, const char* kind, const std::string& message) noexcept {
    jclass cls = env->FindClass(cls_name);
    if (!cls) return;  // NoClassDefFoundError is pending: that says enough
    jstring jmsg = nullptr;
    jstring jkind = nullptr;
    try {
        jmsg = to_jstring(env, message);
        if (kind) jkind = to_jstring(env, kind);
    } catch (...) {
        env->DeleteLocalRef(cls);
        return;  // an OutOfMemoryError is pending
    }
    jmethodID ctor = kind ? env->GetMethodID(cls, "<init>", "(Ljava/lang/String;Ljava/lang/String;)V")
                          : env->GetMethodID(cls, "<init>", "(Ljava/lang/String;)V");
    if (ctor) {
        auto obj = static_cast<jthrowable>(kind ? env->NewObject(cls, ctor, jkind, jmsg)
                                                : env->NewObject(cls, ctor, jmsg));
        if (obj) {
            env->Throw(obj);
            env->DeleteLocalRef(obj);
        }
    }
    if (jkind) env->DeleteLocalRef(jkind);
    env->DeleteLocalRef(jmsg);
    env->DeleteLocalRef(cls);
}

constexpr const char* kNativeException = "org/tomodem/core/NativeException";

void append_utf16(std::vector<jchar>& out, char32_t c) {
    if (c < 0x10000) {
        out.push_back(static_cast<jchar>(c));
    } else {
        c -= 0x10000;
        out.push_back(static_cast<jchar>(0xD800 + (c >> 10)));
        out.push_back(static_cast<jchar>(0xDC00 + (c & 0x3FF)));
    }
}

void append_utf8(std::string& out, char32_t c) {
    if (c < 0x80) {
        out += static_cast<char>(c);
    } else if (c < 0x800) {
        out += static_cast<char>(0xC0 | (c >> 6));
        out += static_cast<char>(0x80 | (c & 0x3F));
    } else if (c < 0x10000) {
        out += static_cast<char>(0xE0 | (c >> 12));
        out += static_cast<char>(0x80 | ((c >> 6) & 0x3F));
        out += static_cast<char>(0x80 | (c & 0x3F));
    } else {
        out += static_cast<char>(0xF0 | (c >> 18));
        out += static_cast<char>(0x80 | ((c >> 12) & 0x3F));
        out += static_cast<char>(0x80 | ((c >> 6) & 0x3F));
        out += static_cast<char>(0x80 | (c & 0x3F));
    }
}

}  // namespace

void translate_current_exception(JNIEnv* env) noexcept {
    if (env->ExceptionCheck()) return;  // keep the Java exception that came first
    try {
        throw;
    } catch (const JavaPending&) {
        // already pending
    } catch (const InvalidInput& e) {
        throw_object(env, "java/lang/IllegalArgumentException", nullptr, e.what());
    } catch (const Cancelled& e) {
        throw_object(env, "org/tomodem/core/CancelledException", nullptr, e.what());
    } catch (const IoError& e) {
        throw_object(env, kNativeException, "io", e.what());
    } catch (const NotConverged& e) {
        throw_object(env, kNativeException, "not_converged", e.what());
    } catch (const ResourceLimit& e) {
        throw_object(env, kNativeException, "resource_limit", e.what());
    } catch (const Error& e) {
        throw_object(env, kNativeException, "error", e.what());
    } catch (const std::bad_alloc&) {
        // No allocation of our own here: the message is a literal.
        jclass cls = env->FindClass("java/lang/OutOfMemoryError");
        if (cls) env->ThrowNew(cls, "TomoDEM native code ran out of memory");
    } catch (const std::exception& e) {
        throw_object(env, kNativeException, "internal", std::string("internal error: ") + e.what());
    } catch (...) {
        throw_object(env, kNativeException, "internal", "internal error: unknown C++ exception");
    }
}

void check_java(JNIEnv* env) {
    if (env->ExceptionCheck()) throw JavaPending{};
}

std::string to_utf8(JNIEnv* env, jstring s, const char* what) {
    if (!s) throw InvalidInput(std::string(what) + ": null");
    const jsize n = env->GetStringLength(s);
    std::vector<jchar> u(static_cast<std::size_t>(n));
    env->GetStringRegion(s, 0, n, u.data());
    check_java(env);
    std::string out;
    out.reserve(u.size());
    for (std::size_t i = 0; i < u.size(); ++i) {
        char32_t c = u[i];
        if (c >= 0xD800 && c < 0xDC00 && i + 1 < u.size() && u[i + 1] >= 0xDC00 && u[i + 1] < 0xE000) {
            c = 0x10000 + ((c - 0xD800) << 10) + (u[i + 1] - 0xDC00);
            ++i;
        } else if (c >= 0xD800 && c < 0xE000) {
            c = 0xFFFD;  // lone surrogate
        }
        append_utf8(out, c);
    }
    return out;
}

jstring to_jstring(JNIEnv* env, const std::string& s) {
    std::vector<jchar> u;
    u.reserve(s.size());
    const auto* p = reinterpret_cast<const unsigned char*>(s.data());
    const std::size_t n = s.size();
    for (std::size_t i = 0; i < n;) {
        const unsigned char b = p[i];
        int len = b < 0x80 ? 1 : (b >> 5) == 0x6 ? 2 : (b >> 4) == 0xE ? 3 : (b >> 3) == 0x1E ? 4 : 0;
        char32_t c = len == 1 ? b : len == 2 ? (b & 0x1F) : len == 3 ? (b & 0x0F) : (b & 0x07);
        bool ok = len > 0 && i + len <= n;
        for (int k = 1; ok && k < len; ++k) {
            if ((p[i + k] & 0xC0) != 0x80) ok = false;
            else c = (c << 6) | (p[i + k] & 0x3F);
        }
        if (ok && ((len == 2 && c < 0x80) || (len == 3 && c < 0x800) || (len == 4 && (c < 0x10000 || c > 0x10FFFF)) ||
                   (c >= 0xD800 && c < 0xE000))) {
            ok = false;  // overlong or surrogate
        }
        if (!ok) {
            u.push_back(0xFFFD);
            ++i;
            continue;
        }
        append_utf16(u, c);
        i += static_cast<std::size_t>(len);
    }
    jstring js = env->NewString(u.data(), static_cast<jsize>(u.size()));
    if (!js) throw JavaPending{};
    return js;
}

ProgressCallback progress_callback(JNIEnv* env, jobject listener) {
    if (!listener) return {};
    jclass cls = env->GetObjectClass(listener);
    jmethodID progress = env->GetMethodID(cls, "progress", "(DLjava/lang/String;)Z");
    env->DeleteLocalRef(cls);
    if (!progress) throw JavaPending{};
    struct State {
        std::thread::id owner = std::this_thread::get_id();
        std::string stage;
        double last = -1.0;
        bool go_on = true;
    };
    auto st = std::make_shared<State>();
    return [env, listener, progress, st](double fraction, std::string_view stage) -> bool {
        if (std::this_thread::get_id() != st->owner) return st->go_on;
        if (!st->go_on) return false;
        const bool same_stage = stage == st->stage;
        if (same_stage && fraction < 1.0 && std::abs(fraction - st->last) < 1e-3 && st->last >= 0.0) return true;
        st->last = fraction;
        if (!same_stage) st->stage.assign(stage);
        jstring js = to_jstring(env, st->stage);
        const jboolean go_on = env->CallBooleanMethod(listener, progress, static_cast<jdouble>(fraction), js);
        env->DeleteLocalRef(js);
        check_java(env);
        st->go_on = go_on == JNI_TRUE;
        return st->go_on;
    };
}

}  // namespace tomodem::jni

// GSL's default error handler calls abort(), which would take the JVM with it.
extern "C" JNIEXPORT jint JNICALL JNI_OnLoad(JavaVM*, void*) {
    tomodem::install_error_handlers();
    return JNI_VERSION_1_8;
}
