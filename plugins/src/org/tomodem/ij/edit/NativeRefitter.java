package org.tomodem.ij.edit;

import java.io.IOException;
import java.io.UncheckedIOException;

import org.tomodem.core.ArgList;
import org.tomodem.core.Bead;
import org.tomodem.core.BeadList;
import org.tomodem.core.Detection;
import org.tomodem.core.ProgressListener;

/**
 * Re-fits one bead by the native refinement on its block of the tomograph only:
 * {@code tomodem refine BEADS.csv --gray TOMOGRAM --id ID --out OUT.csv [--container C.json]}, the neighbours held
 * at their listed fits. Unavailable (with the reason) when the native core has no refine
 * command or no tomograph is known.
 */
public final class NativeRefitter extends NativeBeadCommand implements BeadRefitter {
    /** @param voxelUm "" for the tomogram's calibration */
    public NativeRefitter(String tomogram, String voxelUm, ProgressListener progress) {
        this(tomogram, voxelUm, "", progress);
    }

    /** @param container a container JSON that keeps the wall out of the fit ("" for none) */
    public NativeRefitter(String tomogram, String voxelUm, String container, ProgressListener progress) {
        super(tomogram, voxelUm, container, progress);
    }

    @Override
    public String unavailableReason() {
        return unavailableReason(Detection.REFINE_COMMAND);
    }

    /** The native argument list for the re-fit of one bead. */
    public static ArgList args(String beads, long id, String tomogram, String voxelUm, String container,
            String outCsv) {
        return ArgList.of(Detection.REFINE_COMMAND).input("beads", beads).inputIfSet("--gray", tomogram)
                .integer("--id", id, 1).voxelIfSet("--voxel-um", voxelUm).inputIfSet("--container", container)
                .out(outCsv);
    }

    @Override
    public Bead refit(BeadList all, Bead target) {
        try {
            BeadList refit = runOnCopy(all, "tomodem-refit-",
                    (in, out) -> args(in, target.id, tomogram, voxelUm, container, out));
            for (Bead b : refit.beads()) {
                if (b.id != target.id) continue;
                // The native refinement leaves a bead whose fit failed exactly as it was.
                boolean same = b.x == target.x && b.y == target.y && b.z == target.z && b.r == target.r;
                return same ? null : b;
            }
            throw new IllegalStateException("refine wrote no bead " + target.id);
        } catch (IOException e) {
            throw new UncheckedIOException("re-fit of bead " + target.id + ": " + e.getMessage(), e);
        }
    }
}
