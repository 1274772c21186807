package org.tomodem.core;

import java.util.ArrayList;
import java.util.Arrays;
import java.util.Collections;
import java.util.List;

/**
 * Runs the native CLI's subcommands in-process: {@code Commands.run("fit-container", args, l)}
 * does exactly what {@code ./tomodem fit-container ARGS...} does, in this JVM, with progress
 * through the listener. The per-step classes of this package ({@link Segmentation},
 * {@link ContainerFit}, {@link Simulation}, ...) build and check the argument lists; this class
 * only crosses into native code.
 *
 * <pre>
 *   Commands.run("compare", Arrays.asList("ref.csv", "sim.csv", "--json", "c.json"), null);
 *   if (Commands.exists("split")) { ... }
 * </pre>
 *
 * Errors: bad data gives IllegalArgumentException with the core's one-line message,
 * {@link NativeException} a failed read/write or method, {@link CancelledException} a listener
 * that returned false. The JVM carries on after each.
 */
public final class Commands {
    private static List<String> names;

    private Commands() {}

    /**
     * Runs command name with args (the words after the name on the command line).
     *
     * @param listener progress and cancel; null for none
     * @return the command's exit status (0 on success)
     */
    public static int run(String name, List<String> args, ProgressListener listener) {
        if (name == null || name.trim().isEmpty()) throw new IllegalArgumentException("command: none given");
        if (args == null) args = Collections.emptyList();
        for (int i = 0; i < args.size(); i++) {
            if (args.get(i) == null) throw new IllegalArgumentException(name + ": argument " + i + " is null");
        }
        NativeLibrary.load();
        if (!exists(name)) {
            throw new IllegalStateException("the native core has no '" + name + "' command (this build has: "
                    + String.join(", ", names()) + ")");
        }
        int rc = nativeRun(name, args.toArray(new String[0]), listener);
        if (rc != 0) throw new NativeException(NativeException.ERROR, name + " ended with status " + rc);
        return rc;
    }

    /** The commands this build of the native core has, in name order. */
    public static synchronized List<String> names() {
        if (names == null) {
            NativeLibrary.load();
            names = Collections.unmodifiableList(new ArrayList<String>(Arrays.asList(nativeNames())));
        }
        return names;
    }

    /** True if this build of the native core has the command (some are added by later work). */
    public static boolean exists(String name) {
        return names().contains(name);
    }

    /** The command's --help text. */
    public static String usage(String name) {
        NativeLibrary.load();
        return nativeUsage(name);
    }

    private static native int nativeRun(String name, String[] args, ProgressListener listener);

    private static native String[] nativeNames();

    private static native String nativeUsage(String name);
}
