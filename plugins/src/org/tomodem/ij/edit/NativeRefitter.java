package org.tomodem.ij.edit;

import java.io.IOException;
import java.io.UncheckedIOException;
import java.nio.file.Files;
import java.nio.file.Path;

import org.tomodem.core.ArgList;
import org.tomodem.core.Bead;
import org.tomodem.core.BeadList;
import org.tomodem.core.Commands;
import org.tomodem.core.Detection;
import org.tomodem.core.ProgressListener;

/**
 * Re-fits one bead by the native refinement on its block of the tomograph only:
 * {@code tomodem refine BEADS.csv --gray TOMOGRAM --id ID --out OUT.csv [--container C.json]}, the neighbours held
 * at their listed fits. Unavailable (with the reason) when the native core has no refine
 * command or no tomograph is known.
 */
public final class NativeRefitter implements BeadRefitter {
    private final String tomogram;
    private final String voxelUm;
    private final String container;
    private final ProgressListener progress;

    /** @param voxelUm "" for the tomogram's calibration */
    public NativeRefitter(String tomogram, String voxelUm, ProgressListener progress) {
        this(tomogram, voxelUm, "", progress);
    }

    /** @param container a container JSON that keeps the wall out of the fit ("" for none) */
    public NativeRefitter(String tomogram, String voxelUm, String container, ProgressListener progress) {
        this.tomogram = tomogram;
        this.voxelUm = voxelUm == null ? "" : voxelUm;
        this.container = container == null ? "" : container;
        this.progress = progress;
    }

    @Override
    public String unavailableReason() {
        if (tomogram == null || tomogram.trim().isEmpty()) return "no tomograph is given (image=...)";
        if (!new java.io.File(tomogram).exists()) return "the tomograph " + tomogram + " does not exist";
        try {
            if (!Commands.exists(Detection.REFINE_COMMAND)) {
                return "this build of the native core has no '" + Detection.REFINE_COMMAND + "' command";
            }
        } catch (UnsatisfiedLinkError e) {
            return "the native library did not load (" + e.getMessage() + ")";
        }
        return null;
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
        Path dir = null;
        try {
            dir = Files.createTempDirectory("tomodem-refit-");
            Path in = dir.resolve("beads.csv");
            Path out = dir.resolve("refit.csv");
            all.write(in);
            args(in.toString(), target.id, tomogram, voxelUm, container, out.toString()).run(progress);
            for (Bead b : BeadList.read(out).beads()) {
                if (b.id != target.id) continue;
                // The native refinement leaves a bead whose fit failed exactly as it was.
                boolean same = b.x == target.x && b.y == target.y && b.z == target.z && b.r == target.r;
                return same ? null : b;
            }
            throw new IllegalStateException("refine wrote no bead " + target.id);
        } catch (IOException e) {
            throw new UncheckedIOException("re-fit of bead " + target.id + ": " + e.getMessage(), e);
        } finally {
            if (dir != null) {
                for (String f : new String[] {"beads.csv", "refit.csv"}) {
                    try {
                        Files.deleteIfExists(dir.resolve(f));
                    } catch (IOException ignored) {
                        // a temp folder left behind is harmless
                    }
                }
                try {
                    Files.deleteIfExists(dir);
                } catch (IOException ignored) {
                    // as above
                }
            }
        }
    }
}
