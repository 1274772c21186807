package org.tomodem.ij.edit;

import org.tomodem.core.Bead;
import org.tomodem.core.BeadList;

/**
 * Re-fits one bead's centre and radius to the gray tomograph. The editor's implementation runs
 * the native refinement on that bead's block only ({@link NativeRefitter}); tests give their own.
 */
public interface BeadRefitter {
    /** A line saying why a re-fit cannot run here (no tomograph, no native command), or null if it can. */
    String unavailableReason();

    /**
     * The re-fitted bead (its centre, radius and, where set, quality are used), or null when the
     * fit failed and the bead keeps its values.
     *
     * @param all the whole list as it is now (the neighbours are held at their fits)
     */
    Bead refit(BeadList all, Bead target);
}
