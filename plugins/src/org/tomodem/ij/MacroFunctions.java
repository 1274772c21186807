package org.tomodem.ij;

import org.tomodem.core.Commands;

/**
 * Small functions for macros through {@code call(...)}: whether this build's native core has a
 * command (macros skip the steps of a build that lacks one), and the commands it has.
 *
 * <pre>
 *   if (call("org.tomodem.ij.MacroFunctions.hasCommand", "sensitivity") == "1") run("Sensitivity Analysis", ...);
 * </pre>
 */
public final class MacroFunctions {
    private MacroFunctions() {}

    /** "1" if the native core has the command, else "0". */
    public static String hasCommand(String name) {
        return Commands.exists(name) ? "1" : "0";
    }

    /**
     * The screen position ("X Y", pixels) of the point (x, y) um on the current image's canvas,
     * for GUI tests that click a bead with xdotool; "" if the image has no window.
     */
    public static String screenPoint(String xUm, String yUm) {
        ij.ImagePlus imp = ij.WindowManager.getCurrentImage();
        if (imp == null || imp.getWindow() == null) return "";
        ij.gui.ImageCanvas c = imp.getCanvas();
        double[] s = org.tomodem.ij.edit.BeadOverlay.voxelUm(imp);
        java.awt.Point origin = c.getLocationOnScreen();
        int x = origin.x + c.screenXD(Double.parseDouble(xUm) / s[0]);
        int y = origin.y + c.screenYD(Double.parseDouble(yUm) / s[1]);
        return x + " " + y;
    }

    /** The native commands, comma-separated. */
    public static String commands() {
        return String.join(",", Commands.names());
    }
}
