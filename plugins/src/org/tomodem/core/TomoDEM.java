package org.tomodem.core;

import java.io.File;

/**
 * Entry points of the TomoDEM native core for Java: plain Java, no ImageJ types, so it runs in
 * headless tests, scripts and any host. Every method checks its arguments before it calls the
 * native library (bad arguments give IllegalArgumentException naming the argument and value);
 * errors of the core arrive as IllegalArgumentException (bad data), {@link NativeException},
 * {@link CancelledException} or OutOfMemoryError, and the JVM carries on.
 *
 * <pre>
 *   String v = TomoDEM.version();                       // "0.1.0"
 *   TiffInfo info = TomoDEM.readTiffInfo("scan.tif");   // dimensions, type, calibration
 *   try (TiffStackReader r = TomoDEM.openTiff("scan.tif")) { byte[] s = (byte[]) r.readSlice(0); }
 * </pre>
 */
public final class TomoDEM {
    private TomoDEM() {}

    /** The core's version, e.g. "0.1.0". */
    public static String version() {
        NativeLibrary.load();
        return nativeVersion();
    }

    /** The libraries the core was built with, one per line ("Eigen 3.4.0", ...). */
    public static String libraryVersions() {
        NativeLibrary.load();
        return nativeLibraryVersions();
    }

    /**
     * Reads a TIFF stack's dimensions, voxel type and calibration from its headers, without the
     * pixel data. A corrupt, truncated or unsupported file (compressed, RGB, 1-bit, tiled) gives
     * IllegalArgumentException or NativeException with the core's one-line message naming the
     * file and the reason.
     *
     * @param path a TIFF stack, or a folder of single-slice TIFFs in name order
     */
    public static TiffInfo readTiffInfo(String path) {
        checkInputPath(path, "path");
        NativeLibrary.load();
        return TiffStackReader.nativeReadInfo(path);
    }

    /** Opens a TIFF stack for reading slice by slice; see {@link TiffStackReader}. */
    public static TiffStackReader openTiff(String path) {
        return TiffStackReader.open(path);
    }

    static void checkInputPath(String path, String what) {
        if (path == null || path.trim().isEmpty()) {
            throw new IllegalArgumentException(what + ": no file given");
        }
        File f = new File(path);
        if (!f.exists()) throw new IllegalArgumentException(what + ": no such file: " + path);
        if (!f.canRead()) throw new IllegalArgumentException(what + ": cannot read " + path);
    }

    private static native String nativeVersion();

    private static native String nativeLibraryVersions();
}
