package org.tomodem.core;

import java.io.File;
import java.io.IOException;
import java.io.InputStream;
import java.nio.file.Files;
import java.nio.file.Path;
import java.nio.file.StandardCopyOption;
import java.util.Locale;

/**
 * Loads libtomodem_jni once, on first use.
 *
 * <p>The plugin jar carries the library at {@code native/<os>-<arch>/libtomodem_jni.so}; it is
 * copied to a private temporary folder (owner-only permissions) and loaded from there, so the
 * same jar works dropped into any Fiji.app/plugins folder. Without a library in the jar (a
 * development build, a packager's split install) it falls back to {@code
 * System.loadLibrary("tomodem_jni")} through {@code java.library.path}. The system property
 * {@code tomodem.jni.library} names a library file to load instead of both.
 *
 * <pre>
 *   NativeLibrary.load();                  // idempotent; every native entry point calls it
 *   String from = NativeLibrary.source();  // "jar:native/linux-x86_64/libtomodem_jni.so"
 * </pre>
 */
public final class NativeLibrary {
    /** The library's base name, as System.loadLibrary spells it. */
    public static final String NAME = "tomodem_jni";

    private static volatile String source;
    private static String failure;

    private NativeLibrary() {}

    /**
     * Loads the library if it is not loaded yet.
     *
     * @throws UnsatisfiedLinkError naming every place that was tried and why each failed
     */
    public static void load() {
        if (source != null) return;
        synchronized (NativeLibrary.class) {
            if (source != null) return;
            if (failure != null) throw new UnsatisfiedLinkError(failure);
            StringBuilder tried = new StringBuilder();
            String loaded = tryExplicit(tried);
            if (loaded == null) loaded = tryJar(tried);
            if (loaded == null) loaded = tryLibraryPath(tried);
            if (loaded == null) {
                failure = "TomoDEM's native library could not be loaded on " + platform() + ": "
                        + tried + ". Build it with ./tomodem build, or use a TomoDEM_.jar built"
                        + " for this platform.";
                throw new UnsatisfiedLinkError(failure);
            }
            source = loaded;
        }
    }

    /** Where the library was loaded from, or null if it is not loaded. */
    public static String source() {
        return source;
    }

    /** The jar folder for this platform, e.g. "linux-x86_64". */
    public static String platform() {
        String os = System.getProperty("os.name", "unknown").toLowerCase(Locale.ROOT);
        if (os.startsWith("linux")) os = "linux";
        else if (os.startsWith("mac") || os.startsWith("darwin")) os = "darwin";
        else if (os.startsWith("windows")) os = "windows";
        String arch = System.getProperty("os.arch", "unknown").toLowerCase(Locale.ROOT);
        if (arch.equals("amd64") || arch.equals("x86_64")) arch = "x86_64";
        else if (arch.equals("arm64") || arch.equals("aarch64")) arch = "aarch64";
        return os + "-" + arch;
    }

    /** The library's path inside the jar, e.g. "native/linux-x86_64/libtomodem_jni.so". */
    public static String resourcePath() {
        return "native/" + platform() + "/" + System.mapLibraryName(NAME);
    }

    private static String tryExplicit(StringBuilder tried) {
        String path = System.getProperty("tomodem.jni.library");
        if (path == null || path.isEmpty()) return null;
        try {
            System.load(new File(path).getAbsolutePath());
            return path;
        } catch (UnsatisfiedLinkError e) {
            note(tried, "-Dtomodem.jni.library=" + path + " (" + e.getMessage() + ")");
            return null;
        }
    }

    private static String tryJar(StringBuilder tried) {
        String resource = resourcePath();
        InputStream in = NativeLibrary.class.getClassLoader() == null
                ? ClassLoader.getSystemResourceAsStream(resource)
                : NativeLibrary.class.getClassLoader().getResourceAsStream(resource);
        if (in == null) {
            note(tried, "no " + resource + " in the jar");
            return null;
        }
        Path dir = null;
        Path lib = null;
        try {
            try {
                dir = Files.createTempDirectory("tomodem-jni-");
                lib = dir.resolve(System.mapLibraryName(NAME));
                Files.copy(in, lib, StandardCopyOption.REPLACE_EXISTING);
            } finally {
                in.close();
            }
            System.load(lib.toAbsolutePath().toString());
            return "jar:" + resource;
        } catch (IOException e) {
            note(tried, "extracting " + resource + " to " + dir + " failed (" + e.getMessage() + ")");
            return null;
        } catch (UnsatisfiedLinkError e) {
            note(tried, resource + " from the jar did not load (" + e.getMessage() + ")");
            return null;
        } finally {
            removeCopy(dir, lib);
        }
    }

    // Once loaded, a POSIX system keeps the mapping after the file is gone, so the copy is
    // removed at once and a crash leaves nothing behind; elsewhere it goes at JVM exit.
    private static void removeCopy(Path dir, Path lib) {
        if (dir == null) return;
        boolean windows = platform().startsWith("windows");
        if (!windows) {
            try {
                if (lib != null) Files.deleteIfExists(lib);
                Files.deleteIfExists(dir);
                return;
            } catch (IOException ignored) {
                // fall through to deleteOnExit
            }
        }
        dir.toFile().deleteOnExit();
        if (lib != null) lib.toFile().deleteOnExit();
    }

    private static String tryLibraryPath(StringBuilder tried) {
        try {
            System.loadLibrary(NAME);
            return "java.library.path";
        } catch (UnsatisfiedLinkError e) {
            note(tried, "not on java.library.path=" + System.getProperty("java.library.path")
                    + " (" + e.getMessage() + ")");
            return null;
        }
    }

    private static void note(StringBuilder tried, String what) {
        if (tried.length() > 0) tried.append("; ");
        tried.append(what);
    }
}
