package org.tomodem.core;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertNotNull;
import static org.junit.jupiter.api.Assertions.assertTrue;

import org.junit.jupiter.api.Test;

/** Loading the JNI library from the jar (or java.library.path) and the versions it reports. */
class NativeLibraryTest {
    @Test
    void loadsOnceAndSaysFromWhere() {
        NativeLibrary.load();
        NativeLibrary.load();
        String source = NativeLibrary.source();
        assertNotNull(source);
        // ctest runs this suite twice: from TomoDEM_.jar, and from the bare classes with
        // -Djava.library.path; each run says which source it expects.
        String expected = System.getProperty("tomodem.test.expect_source");
        if (expected != null) assertEquals(expected, source);
    }

    @Test
    void resourcePathNamesThisPlatform() {
        assertTrue(NativeLibrary.platform().matches("[a-z]+-[a-z0-9_]+"), NativeLibrary.platform());
        assertEquals("native/" + NativeLibrary.platform() + "/" + System.mapLibraryName("tomodem_jni"),
                NativeLibrary.resourcePath());
    }

    @Test
    void versionIsTheProjectVersion() {
        String expected = System.getProperty("tomodem.test.version");
        String v = TomoDEM.version();
        assertTrue(v.matches("\\d+\\.\\d+\\.\\d+"), v);
        if (expected != null) assertEquals(expected, v);
    }

    @Test
    void libraryVersionsNameTheCoreLibraries() {
        String libs = TomoDEM.libraryVersions();
        for (String name : new String[] {"Eigen ", "GSL ", "libtiff "}) {
            assertTrue(libs.contains(name), "missing " + name + "in:\n" + libs);
        }
    }
}
