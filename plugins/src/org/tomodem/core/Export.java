package org.tomodem.core;

/**
 * Results for other programs: a scene as a LIGGGHTS input deck with the same contact law
 * ({@code tomodem export-liggghts}), and beads rendered into a calibrated stack on the grid of
 * a tomograph ({@code tomodem render}), to lay over the image or open in any viewer.
 *
 * <pre>
 *   Export.liggghtsArgs("scene.json", "liggghts").run(null);
 * </pre>
 */
public final class Export {
    private Export() {}

    public static ArgList liggghtsArgs(String scene, String outDir) {
        return ArgList.of("export-liggghts").input("scene", scene).outDir(outDir);
    }

    /**
     * render BEADS.csv --out IMAGE.tif [--like TOMOGRAM] [--voxel-um S] [--container C.json]
     *
     * @param like a tomograph whose grid and calibration the rendering takes ("" for one fitted to the beads)
     */
    public static ArgList renderArgs(String beads, String outTiff, String like, String voxelUm, String container) {
        return ArgList.of("render").input("beads", beads).out(outTiff).inputIfSet("--like", like)
                .voxelIfSet("--voxel-um", voxelUm).inputIfSet("--container", container);
    }
}
