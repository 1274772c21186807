package org.tomodem.ij.edit;

import java.io.File;
import java.io.IOException;
import java.nio.file.Files;
import java.nio.file.Path;

import org.tomodem.core.ArgList;
import org.tomodem.core.BeadList;
import org.tomodem.core.Commands;
import org.tomodem.core.ProgressListener;

/**
 * What the editor's native split and re-fit share: the tomograph, its voxel size and the
 * container they run on; the reason a command cannot run here; and one run of a native command
 * on a copy of the whole bead list in a temporary folder (the editor's list is in memory, the
 * native commands read and write CSV files), whose output list is read back and the folder
 * removed.
 */
abstract class NativeBeadCommand {
    /** Builds the native argument list from the input and output CSV paths. */
    interface Args {
        ArgList build(String inCsv, String outCsv);
    }

    final String tomogram;
    final String voxelUm;
    final String container;
    final ProgressListener progress;

    /**
     * @param voxelUm "" for the tomogram's calibration
     * @param container a container JSON that keeps the bright wall out of the fit ("" for none)
     */
    NativeBeadCommand(String tomogram, String voxelUm, String container, ProgressListener progress) {
        this.tomogram = tomogram;
        this.voxelUm = voxelUm == null ? "" : voxelUm;
        this.container = container == null ? "" : container;
        this.progress = progress;
    }

    /** A line saying why {@code command} cannot run here, or null if it can. */
    String unavailableReason(String command) {
        if (tomogram == null || tomogram.trim().isEmpty()) return "no tomograph is given (image=...)";
        if (!new File(tomogram).exists()) return "the tomograph " + tomogram + " does not exist";
        try {
            if (!Commands.exists(command)) return "this build of the native core has no '" + command + "' command";
        } catch (UnsatisfiedLinkError e) {
            return "the native library did not load (" + e.getMessage() + ")";
        }
        return null;
    }

    /** Writes {@code all} to a temporary CSV, runs the command, and returns the list it wrote. */
    BeadList runOnCopy(BeadList all, String tempPrefix, Args args) throws IOException {
        Path dir = Files.createTempDirectory(tempPrefix);
        Path in = dir.resolve("beads.csv");
        Path out = dir.resolve("out.csv");
        try {
            all.write(in);
            args.build(in.toString(), out.toString()).run(progress);
            return BeadList.read(out);
        } finally {
            for (Path p : new Path[] {in, out, dir}) {
                try {
                    Files.deleteIfExists(p);
                } catch (IOException ignored) {
                    // a temp file left behind is harmless
                }
            }
        }
    }
}
