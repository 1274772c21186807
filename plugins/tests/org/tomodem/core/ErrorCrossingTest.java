package org.tomodem.core;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertThrows;
import static org.junit.jupiter.api.Assertions.assertTrue;

import org.junit.jupiter.api.AfterEach;
import org.junit.jupiter.api.Test;

/**
 * Every C++ exception type crosses the JNI guard as its Java counterpart, with its message, and
 * the JVM and the library carry on to the next call (issue 2, item 5).
 */
class ErrorCrossingTest {
    /** After each crossing the native library must still answer. */
    @AfterEach
    void nextNativeCallStillWorks() {
        assertTrue(TomoDEM.version().matches("\\d+\\.\\d+\\.\\d+.*"), TomoDEM.version());
    }

    @Test
    void invalidInputBecomesIllegalArgumentExceptionWithItsMessage() {
        IllegalArgumentException e = assertThrows(IllegalArgumentException.class,
                () -> NativeDiagnostics.raise("invalid_input", "beads.csv line 7: r_um = -1 is not positive"));
        assertEquals("beads.csv line 7: r_um = -1 is not positive", e.getMessage());
    }

    @Test
    void ioErrorBecomesNativeExceptionOfKindIo() {
        NativeException e = assertThrows(NativeException.class,
                () -> NativeDiagnostics.raise("io", "cannot write /ro/out.csv: Permission denied"));
        assertEquals(NativeException.IO, e.getKind());
        assertEquals("cannot write /ro/out.csv: Permission denied", e.getMessage());
    }

    @Test
    void notConvergedAndResourceLimitKeepTheirKinds() {
        NativeException a = assertThrows(NativeException.class,
                () -> NativeDiagnostics.raise("not_converged", "sphere fit: 50 iterations"));
        assertEquals(NativeException.NOT_CONVERGED, a.getKind());
        assertEquals("sphere fit: 50 iterations", a.getMessage());
        NativeException b = assertThrows(NativeException.class,
                () -> NativeDiagnostics.raise("resource_limit", "needs 30 GB; use --downsample 2"));
        assertEquals(NativeException.RESOURCE_LIMIT, b.getKind());
        assertEquals("needs 30 GB; use --downsample 2", b.getMessage());
    }

    @Test
    void cancelledBecomesCancelledException() {
        CancelledException e = assertThrows(CancelledException.class,
                () -> NativeDiagnostics.raise("cancelled", "cancelled by the user during settle"));
        assertEquals("cancelled by the user during settle", e.getMessage());
    }

    @Test
    void badAllocBecomesOutOfMemoryError() {
        OutOfMemoryError e = assertThrows(OutOfMemoryError.class,
                () -> NativeDiagnostics.raise("bad_alloc", "ignored"));
        assertEquals("TomoDEM native code ran out of memory", e.getMessage());
    }

    @Test
    void foreignExceptionsBecomeInternalNativeExceptions() {
        NativeException a = assertThrows(NativeException.class,
                () -> NativeDiagnostics.raise("std", "vector::_M_range_check"));
        assertEquals(NativeException.INTERNAL, a.getKind());
        assertEquals("internal error: vector::_M_range_check", a.getMessage());
        NativeException b = assertThrows(NativeException.class,
                () -> NativeDiagnostics.raise("unknown", "x"));
        assertEquals(NativeException.INTERNAL, b.getKind());
        assertEquals("internal error: unknown C++ exception", b.getMessage());
    }

    @Test
    void gslDomainErrorThrowsInsteadOfAborting() {
        // With GSL's default handler this call would abort() the JVM (rc 134).
        IllegalArgumentException e = assertThrows(IllegalArgumentException.class,
                () -> NativeDiagnostics.raise("gsl_domain", "log of a negative radius"));
        assertTrue(e.getMessage().startsWith("log of a negative radius: "), e.getMessage());
        assertTrue(e.getMessage().contains("domain"), e.getMessage());
    }

    @Test
    void eigenSizeCheckThrowsInsteadOfAborting() {
        NativeException e = assertThrows(NativeException.class,
                () -> NativeDiagnostics.raise("eigen_assert", "odd"));
        assertEquals(NativeException.ERROR, e.getKind());
        assertTrue(e.getMessage().startsWith("internal check failed in Eigen"), e.getMessage());
    }

    @Test
    void messagesKeepEveryUnicodeCharacter() {
        String m = "voxel 0.5 \u00b5m \u2013 Stra\u00dfe \u65e5\u672c \ud835\udefc \u00e9";
        IllegalArgumentException e = assertThrows(IllegalArgumentException.class,
                () -> NativeDiagnostics.raise("invalid_input", m));
        assertEquals(m, e.getMessage());
    }

    @Test
    void manyErrorsInARowLeaveTheJvmWorking() {
        for (int i = 0; i < 2000; i++) {
            final int n = i;
            NativeException e = assertThrows(NativeException.class,
                    () -> NativeDiagnostics.raise("io", "round " + n));
            assertEquals("round " + n, e.getMessage());
        }
    }

    @Test
    void badArgumentsAreRefusedBeforeTheNativeCall() {
        IllegalArgumentException a = assertThrows(IllegalArgumentException.class,
                () -> NativeDiagnostics.raise("segfault", "m"));
        assertTrue(a.getMessage().startsWith("kind: 'segfault' is not one of"), a.getMessage());
        assertThrows(IllegalArgumentException.class, () -> NativeDiagnostics.raise("io", null));
        assertThrows(IllegalArgumentException.class, () -> NativeDiagnostics.countSteps(0, "s", null));
    }
}
