package org.tomodem.core;

import java.util.Arrays;
import java.util.List;

/**
 * Native functions that exist to prove the JNI bridge on the machine at hand (the tests call
 * them; so can a user chasing a broken install): {@link #raise} throws each C++ exception type
 * the guard knows, and {@link #countSteps} reports progress through a listener as long work does.
 */
public final class NativeDiagnostics {
    /** The kinds {@link #raise} understands, with the C++ exception each one throws. */
    public static final List<String> KINDS = Arrays.asList(
            "invalid_input",   // tomodem::InvalidInput    -> IllegalArgumentException
            "io",              // tomodem::IoError         -> NativeException(io)
            "not_converged",   // tomodem::NotConverged    -> NativeException(not_converged)
            "resource_limit",  // tomodem::ResourceLimit   -> NativeException(resource_limit)
            "cancelled",       // tomodem::Cancelled       -> CancelledException
            "bad_alloc",       // std::bad_alloc           -> OutOfMemoryError
            "std",             // std::runtime_error       -> NativeException(internal)
            "unknown",         // a thrown int             -> NativeException(internal)
            "gsl_domain",      // a real GSL domain error through check_gsl -> IllegalArgumentException
            "eigen_assert");   // a real Eigen size check  -> NativeException(error)

    private NativeDiagnostics() {}

    /** Throws, from C++, the exception named by kind (one of {@link #KINDS}) with message. */
    public static void raise(String kind, String message) {
        if (kind == null || !KINDS.contains(kind)) {
            throw new IllegalArgumentException("kind: '" + kind + "' is not one of " + KINDS);
        }
        if (message == null) throw new IllegalArgumentException("message: null");
        NativeLibrary.load();
        nativeRaise(kind, message);
    }

    /**
     * Counts to steps through a tomodem::Progress named stage, reporting after each step, and
     * returns the count reached; a listener that returns false stops it with
     * CancelledException, one that throws has its exception passed through unchanged.
     */
    public static long countSteps(long steps, String stage, ProgressListener listener) {
        if (steps < 1) throw new IllegalArgumentException("steps: " + steps + " is not positive");
        if (stage == null) throw new IllegalArgumentException("stage: null");
        NativeLibrary.load();
        return nativeCountSteps(steps, stage, listener);
    }

    private static native void nativeRaise(String kind, String message);

    private static native long nativeCountSteps(long steps, String stage, ProgressListener listener);
}
