package org.tomodem.ij;

import ij.IJ;

import org.tomodem.core.ProgressListener;

/**
 * Forwards native progress to ImageJ's progress bar and status line; Esc cancels (the listener
 * then returns false and the native work stops with CancelledException). Create one per
 * command run: it clears a stale Esc first.
 */
public final class ImageJProgress implements ProgressListener {
    private final String command;

    public ImageJProgress(String command) {
        this.command = command;
        IJ.resetEscape();
    }

    @Override
    public boolean progress(double fraction, String stage) {
        IJ.showProgress(fraction);
        IJ.showStatus(command + ": " + stage + " " + Math.round(100 * fraction) + "% (Esc cancels)");
        return !IJ.escapePressed();
    }

    /** Clears the progress bar and the status line. */
    public void done() {
        IJ.showProgress(1.0);
        IJ.showStatus("");
    }
}
