package org.tomodem.ij.edit;

import java.io.IOException;
import java.io.UncheckedIOException;
import java.nio.file.Files;
import java.nio.file.Path;
import java.util.ArrayList;
import java.util.List;

import org.tomodem.core.ArgList;
import org.tomodem.core.Bead;
import org.tomodem.core.BeadList;
import org.tomodem.core.Commands;
import org.tomodem.core.ProgressListener;

/**
 * Splits a bead by re-running the native split on its region of the tomograph only:
 * {@code tomodem split BEADS.csv --id ID --k K --image TOMOGRAM --out PARTS.csv [--container C.json]},
 * PARTS.csv holding the k beads that replace it. The container, when known, keeps the bright
 * wall out of the bead's region and of the refinement of its parts. Unavailable (with the reason) when the native core has
 * no split command or no tomograph is known.
 */
public final class NativeSplitter implements BeadSplitter {
    public static final String COMMAND = "split";

    private final String tomogram;
    private final String voxelUm;
    private final String container;
    private final ProgressListener progress;

    /** @param voxelUm "" for the tomogram's calibration */
    public NativeSplitter(String tomogram, String voxelUm, ProgressListener progress) {
        this(tomogram, voxelUm, "", progress);
    }

    /** @param container a container JSON ("" for none) */
    public NativeSplitter(String tomogram, String voxelUm, String container, ProgressListener progress) {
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
            if (!Commands.exists(COMMAND)) return "this build of the native core has no '" + COMMAND + "' command";
        } catch (UnsatisfiedLinkError e) {
            return "the native library did not load (" + e.getMessage() + ")";
        }
        return null;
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
        Path dir = null;
        try {
            dir = Files.createTempDirectory("tomodem-split-");
            Path in = dir.resolve("beads.csv");
            Path out = dir.resolve("parts.csv");
            all.write(in);
            args(in.toString(), target.id, k, tomogram, voxelUm, container, out.toString()).run(progress);
            return new ArrayList<Bead>(BeadList.read(out).beads());
        } catch (IOException e) {
            throw new UncheckedIOException("split of bead " + target.id + ": " + e.getMessage(), e);
        } finally {
            if (dir != null) {
                for (String f : new String[] {"beads.csv", "parts.csv"}) {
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
