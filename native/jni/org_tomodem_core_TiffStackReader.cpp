// JNI for org.tomodem.core.TiffStackReader: the native TIFF reader
// (tomodem::read_tiff_info, tomodem::TiffSlabReader) behind a Java handle.
// The handle is a heap-allocated TiffSlabReader whose address travels as a
// jlong; Java serialises calls on one handle and closes it exactly once.
#include "org_tomodem_core_TiffStackReader.h"

#include <vector>

#include "jni_support.hpp"
#include "tomodem/volume.hpp"

namespace {

using namespace tomodem;
using namespace tomodem::jni;

int bit_depth(VoxelType t) { return static_cast<int>(voxel_bytes(t) * 8); }

jobject make_info(JNIEnv* env, const std::string& path, const TiffStackInfo& info) {
    jclass cls = env->FindClass("org/tomodem/core/TiffInfo");
    check_java(env);
    jmethodID ctor = env->GetMethodID(
        cls, "<init>", "(Ljava/lang/String;JJJLjava/lang/String;IDDDZLjava/lang/String;Z)V");
    check_java(env);
    jstring jpath = to_jstring(env, path);
    jstring jtype = to_jstring(env, to_string(info.type));
    jstring junit = to_jstring(env, info.unit);
    jobject obj = env->NewObject(cls, ctor, jpath, static_cast<jlong>(info.dims.nx),
                                 static_cast<jlong>(info.dims.ny), static_cast<jlong>(info.dims.nz), jtype,
                                 static_cast<jint>(bit_depth(info.type)), info.spacing.x, info.spacing.y,
                                 info.spacing.z, static_cast<jboolean>(info.has_calibration), junit,
                                 static_cast<jboolean>(info.imagej_contiguous));
    env->DeleteLocalRef(junit);
    env->DeleteLocalRef(jtype);
    env->DeleteLocalRef(jpath);
    env->DeleteLocalRef(cls);
    check_java(env);
    return obj;
}

struct ReaderHandle {
    explicit ReaderHandle(const std::string& p) : path(p), reader(p) {}
    std::string path;
    TiffSlabReader reader;
};

ReaderHandle& handle_of(jlong h) {
    if (h == 0) throw InvalidInput("TIFF reader is closed");
    return *reinterpret_cast<ReaderHandle*>(h);
}

// True if pixels is a Java array of the primitive type that holds `t`
// (Set<Type>ArrayRegion does not check, and a mismatch corrupts the heap).
bool holds(JNIEnv* env, jobject pixels, VoxelType t) {
    const char* sig = t == VoxelType::U8 ? "[B" : t == VoxelType::U16 ? "[S" : "[F";
    jclass cls = env->FindClass(sig);
    check_java(env);
    const bool ok = env->IsInstanceOf(pixels, cls) == JNI_TRUE;
    env->DeleteLocalRef(cls);
    return ok;
}

}  // namespace

JNIEXPORT jobject JNICALL Java_org_tomodem_core_TiffStackReader_nativeReadInfo(JNIEnv* env, jclass, jstring jpath) {
    return guarded(env, [&] {
        const std::string path = to_utf8(env, jpath, "path");
        return make_info(env, path, read_tiff_info(path));
    });
}

JNIEXPORT jlong JNICALL Java_org_tomodem_core_TiffStackReader_nativeOpen(JNIEnv* env, jclass, jstring jpath) {
    return guarded(env, [&] {
        const std::string path = to_utf8(env, jpath, "path");
        return reinterpret_cast<jlong>(new ReaderHandle(path));
    });
}

JNIEXPORT jobject JNICALL Java_org_tomodem_core_TiffStackReader_nativeInfo(JNIEnv* env, jclass, jlong h) {
    return guarded(env, [&] {
        auto& r = handle_of(h);
        return make_info(env, r.path, r.reader.info());
    });
}

JNIEXPORT void JNICALL Java_org_tomodem_core_TiffStackReader_nativeReadSlices(JNIEnv* env, jclass, jlong h, jlong k0,
                                                                             jlong count, jobject pixels) {
    guarded(env, [&] {
        auto& r = handle_of(h);
        const auto& info = r.reader.info();
        if (k0 < 0 || count < 0 || static_cast<std::size_t>(k0 + count) > info.dims.nz) {
            throw InvalidInput(r.path + ": slices " + std::to_string(k0) + ".." + std::to_string(k0 + count - 1) +
                               " are outside the stack of " + std::to_string(info.dims.nz));
        }
        const std::size_t n = static_cast<std::size_t>(count) * info.dims.slice();
        if (!pixels || !holds(env, pixels, info.type)) {
            throw InvalidInput(r.path + ": pixel array is not of the stack's type " + to_string(info.type));
        }
        if (static_cast<std::size_t>(env->GetArrayLength(static_cast<jarray>(pixels))) != n) {
            throw InvalidInput(r.path + ": pixel array does not have " + std::to_string(n) + " elements");
        }
        // Read into our own buffer, then copy: disk I/O must not run inside a
        // GetPrimitiveArrayCritical section, which stalls the garbage collector.
        std::vector<unsigned char> buf(n * voxel_bytes(info.type));
        r.reader.read_raw(static_cast<std::size_t>(k0), static_cast<std::size_t>(count), buf.data());
        const auto len = static_cast<jsize>(n);
        switch (info.type) {
            case VoxelType::U8:
                env->SetByteArrayRegion(static_cast<jbyteArray>(pixels), 0, len,
                                        reinterpret_cast<const jbyte*>(buf.data()));
                break;
            case VoxelType::U16:
                env->SetShortArrayRegion(static_cast<jshortArray>(pixels), 0, len,
                                         reinterpret_cast<const jshort*>(buf.data()));
                break;
            case VoxelType::F32:
                env->SetFloatArrayRegion(static_cast<jfloatArray>(pixels), 0, len,
                                         reinterpret_cast<const jfloat*>(buf.data()));
                break;
        }
        check_java(env);  // ArrayStoreException if the Java array has the wrong type
    });
}

JNIEXPORT void JNICALL Java_org_tomodem_core_TiffStackReader_nativeClose(JNIEnv* env, jclass, jlong h) {
    guarded(env, [&] { delete reinterpret_cast<ReaderHandle*>(h); });
}
