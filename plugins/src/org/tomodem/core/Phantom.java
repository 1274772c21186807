package org.tomodem.core;

/**
 * Synthetic tomographs with ground truth ({@code tomodem phantom}): DIR/tomogram.tif,
 * DIR/truth.csv, DIR/container.json, DIR/params.json, and with afterOpening the same packing
 * after the hole was opened (tomogram_after.tif, truth_after.csv).
 *
 * <pre>
 *   Phantom.generate("tiny", 1, "/tmp/ph", Double.NaN, false, null);
 * </pre>
 */
public final class Phantom {
    /** The presets of CONTRACT.md (Table I of the paper, and the small ones). */
    public static final String[] PRESETS = {"tiny", "small", "medium", "3_1", "3_2", "3_3", "4_5", "3b_1", "3b_3",
            "4b_1", "4b_2", "4b_3"};

    private Phantom() {}

    /** @param voxelUm NaN for the preset's 4 um */
    public static ArgList args(String preset, long seed, String outDir, double voxelUm, boolean afterOpening) {
        return ArgList.of("phantom").choice("--preset", preset, PRESETS).integer("--seed", seed, 0).outDir(outDir)
                .positiveIfSet("--voxel-um", voxelUm).flag("--after-opening", afterOpening);
    }

    public static void generate(String preset, long seed, String outDir, double voxelUm, boolean afterOpening,
            ProgressListener p) {
        args(preset, seed, outDir, voxelUm, afterOpening).run(p);
    }
}
