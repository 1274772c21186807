package org.tomodem.core;

/**
 * Receives the progress of long native work and may cancel it. The native side calls it from
 * the thread that made the call, at most about a thousand times per stage; returning false
 * stops the work, which then throws {@link CancelledException}.
 *
 * <pre>
 *   ProgressListener l = (fraction, stage) -&gt; { bar.set(fraction); return !stopRequested; };
 * </pre>
 */
public interface ProgressListener {
    /** A listener that ignores progress and never cancels. */
    ProgressListener NONE = new ProgressListener() {
        @Override
        public boolean progress(double fraction, String stage) {
            return true;
        }
    };

    /**
     * @param fraction done so far, in [0, 1]
     * @param stage the step under way ("distance map", "settle", ...)
     * @return true to go on, false to cancel
     */
    boolean progress(double fraction, String stage);
}
