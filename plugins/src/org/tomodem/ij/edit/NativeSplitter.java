package org.tomodem.ij.edit;

import java.io.IOException;
import java.io.UncheckedIOException;
import java.util.ArrayList;
import java.util.List;

import org.tomodem.core.ArgList;
import org.tomodem.core.Bead;
import org.tomodem.core.BeadList;
import org.tomodem.core.ProgressListener;

/**
 * Splits a bead by re-running the native split on its region of the tomograph only:
 * {@code tomodem split BEADS.csv --id ID --k K --image TOMOGRAM --out PARTS.csv [--container C.json]},
 * PARTS.csv holding the k beads that replace it. The container, when known, keeps the bright
 * wall out of the bead's region and of the refinement of its parts. Unavailable (with the reason) when the native core has
 * no split command or no tomograph is known.
 */
public final class NativeSplitter extends NativeBeadCommand implements BeadSplitter {
    public static final String COMMAND = "split";

    /** @param voxelUm "" for the tomogram's calibration */
    public NativeSplitter(String tomogram, String voxelUm, ProgressListener progress) {
        this(tomogram, voxelUm, "", progress);
    }

    /** @param container a container JSON ("" for none) */
    public NativeSplitter(String tomogram, String voxelUm, String container, ProgressListener progress) {
        super(tomogram, voxelUm, container, progress);
    }

    @Override
    public String unavailableReason() {
        return unavailableReason(COMMAND);
    }

    /** The native argument list for one split. */
    public static ArgList args(String beads, long id, int k, String tomogram, String voxelUm, String outCsv) {
        return args(beads, id, k, tomogram, voxelUm, "", outCsv);
    }

    /** The same with a container JSON ("" for none). */
    public static ArgList args(String beads, long id, int k, String tomogram, String voxelUm, String container,
            String outCsv) {
        return ArgList.of(COMMAND).input("beads", beads).integer("--id", id, 1).integer("--k", k, 2)
                .inputIfSet("--image", tomogram).voxelIfSet("--voxel-um", voxelUm).inputIfSet("--container", container)
                .out(outCsv);
    }

    @Override
    public List<Bead> split(BeadList all, Bead target, int k) {
        try {
            BeadList parts = runOnCopy(all, "tomodem-split-",
                    (in, out) -> args(in, target.id, k, tomogram, voxelUm, container, out));
            return new ArrayList<Bead>(parts.beads());
        } catch (IOException e) {
            throw new UncheckedIOException("split of bead " + target.id + ": " + e.getMessage(), e);
        }
    }
}
