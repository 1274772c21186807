package org.tomodem.ij;

import ij.IJ;
import ij.Macro;

import org.tomodem.core.CancelledException;
import org.tomodem.core.NativeException;

/**
 * How every TomoDEM command reports a failure: the core's one-line message in an error dialog
 * titled by the command (IJ.error, which also aborts a running macro, so a batch run fails with
 * that message), and ImageJ carries on. A cancel (Esc) is not an error: it clears the progress
 * bar, says so in the status bar and stops the macro, if any.
 */
final class CommandErrors {
    private CommandErrors() {}

    /** True for the failures a command reports itself; anything else is a bug for ImageJ's handler. */
    static boolean isReportable(Throwable t) {
        return t instanceof IllegalArgumentException || t instanceof IllegalStateException
                || t instanceof NativeException || t instanceof CancelledException
                || t instanceof UnsatisfiedLinkError || t instanceof OutOfMemoryError;
    }

    static void report(String command, Throwable t) {
        IJ.showProgress(1.0);
        if (t instanceof CancelledException) {
            IJ.showStatus(command + ": cancelled");
            if (IJ.isMacro()) Macro.abort();
            return;
        }
        IJ.showStatus("");
        IJ.error(command, message(t));
    }

    /** The one-line message shown for t. */
    static String message(Throwable t) {
        String m = t.getMessage();
        if (m == null || m.trim().isEmpty()) m = t.getClass().getSimpleName();
        m = m.replace('\n', ' ').replace('\r', ' ').trim();
        if (t instanceof OutOfMemoryError) {
            return "out of memory (" + m + "); open the stack as a virtual stack or raise the"
                    + " memory limit in Edit>Options>Memory & Threads";
        }
        return m;
    }
}
