package org.tomodem.ij.edit;

import java.util.List;

import org.tomodem.core.Bead;
import org.tomodem.core.BeadList;

/**
 * Splits one under-segmented bead into k beads. The editor's implementation re-runs the native
 * split on that bead's region of the tomograph ({@link NativeSplitter}); tests give their own.
 */
public interface BeadSplitter {
    /** A line saying why split cannot run here (no tomograph, no native command), or null if it can. */
    String unavailableReason();

    /**
     * The k beads that replace target, in order; their ids and statuses are set by the editor.
     *
     * @param all the whole list as it is now (the neighbours constrain the split)
     */
    List<Bead> split(BeadList all, Bead target, int k);
}
