package org.tomodem.ij;

import ij.IJ;
import ij.macro.Interpreter;
import ij.plugin.PlugIn;
import ij.text.TextWindow;

import org.tomodem.core.NativeLibrary;
import org.tomodem.core.TomoDEM;

/**
 * Plugins&gt;TomoDEM&gt;About TomoDEM: the versions of TomoDEM, its native core and the libraries
 * the core was built with, and where the native library was loaded from. In batch mode the text
 * goes to the Log. Macros can read it with
 * {@code call("org.tomodem.ij.AboutTomoDEM.text")}.
 */
public class AboutTomoDEM implements PlugIn {
    public static final String TITLE = "About TomoDEM";

    @Override
    public void run(String arg) {
        String text;
        try {
            text = text();
        } catch (RuntimeException | UnsatisfiedLinkError e) {
            if (!CommandErrors.isReportable(e)) throw e;
            CommandErrors.report(TITLE, e);
            return;
        }
        if (Interpreter.isBatchMode()) {
            IJ.log(text);
        } else {
            new TextWindow(TITLE, text, 560, 380);
        }
    }

    /** The text the command shows, one item per line. */
    public static String text() {
        StringBuilder s = new StringBuilder();
        s.append("TomoDEM ").append(TomoDEM.version()).append('\n');
        s.append("Tomography + distinct-element method for granular packings\n");
        s.append("(after Tsukahara et al., Phys. Rev. E 77, 061306 (2008))\n\n");
        s.append("native core, built with:\n");
        for (String line : TomoDEM.libraryVersions().split("\n")) s.append("  ").append(line).append('\n');
        s.append("native library: ").append(NativeLibrary.source()).append('\n');
        s.append("ImageJ ").append(IJ.getFullVersion()).append(", Java ")
                .append(System.getProperty("java.version")).append(" (")
                .append(System.getProperty("os.arch")).append(')');
        return s.toString();
    }

    /** The core's version, for macros: {@code call("org.tomodem.ij.AboutTomoDEM.version")}. */
    public static String version() {
        return TomoDEM.version();
    }
}
