package org.tomodem.core;

/**
 * The DEM replay: a scene of the paper's protocol from beads and container with a Table II
 * preset ({@code tomodem scene}), and its simulation ({@code tomodem simulate}): DIR/final.csv,
 * DIR/&lt;phase&gt;.csv, DIR/summary.json, DIR/energy.csv, DIR/snapshots/.
 *
 * <pre>
 *   Simulation.scene("beads.csv", "container.json", "S4_5", "scene.json", 1);
 *   Simulation.simulate("scene.json", "sim", 0, listener);
 * </pre>
 */
public final class Simulation {
    /** Table II of the paper as scene presets (CONTRACT.md). */
    public static final String[] PRESETS = {"S3_1", "S3_2", "S3_3", "S4_5", "S3b_1", "S3b_3", "S4b_1", "S4b_2",
            "S4b_3_a", "S4b_3_b"};

    private Simulation() {}

    /** @param keepHole keep the container's hole radius instead of the preset's */
    public static ArgList sceneArgs(String beads, String container, String preset, String outScene, long seed,
            boolean keepHole) {
        return ArgList.of("scene").input("beads", beads).input("container", container).choice("--preset", preset, PRESETS)
                .out(outScene).integer("--seed", seed, 0).flag("--keep-hole", keepHole);
    }

    public static void scene(String beads, String container, String preset, String outScene, long seed,
            boolean keepHole) {
        sceneArgs(beads, container, preset, outScene, seed, keepHole).run(null);
    }

    /** @param threads 0 for all cores (the result does not depend on it) */
    public static ArgList simulateArgs(String scene, String outDir, int threads) {
        return ArgList.of("simulate").input("scene", scene).outDir(outDir).integerIfAtLeast("--threads", threads, 1);
    }

    public static void simulate(String scene, String outDir, int threads, ProgressListener p) {
        simulateArgs(scene, outDir, threads).run(p);
    }
}
