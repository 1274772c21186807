package org.tomodem.core;

/**
 * The detection chain one stage at a time, as the CLI's stage commands run it: preprocess
 * (tomograph -> binary 8-bit 0/255), distance map (binary -> 32-bit float, um), watershed
 * (distance -> labels), fit spheres (labels -> bead CSV with merge, split and flags), and the
 * two refinements the menu offers on their own: merging over-segmentation and optimising the
 * spheres on the full-resolution gray image. Every stage image is a calibrated TIFF stack.
 *
 * <pre>
 *   Detection.preprocess("scan.tif", "binary.tif", "", "", null);
 *   Detection.distanceMap("binary.tif", "distance.tif", "", null);
 * </pre>
 */
public final class Detection {
    /** The native command that merges over-segmented regions alone (added by the spheres work). */
    public static final String MERGE_COMMAND = "merge-spheres";
    /** The native command that re-fits a bead list on the gray image alone. */
    public static final String REFINE_COMMAND = "refine";

    private Detection() {}

    /** @param voxelUm "" to use the TIFF calibration, "S" or "SX,SY,SZ" to override it */
    public static ArgList preprocessArgs(String tomogram, String outBinary, String voxelUm, String report,
            String extra) {
        return ArgList.of("preprocess").input("tomogram", tomogram).out(outBinary).voxelIfSet("--voxel-um", voxelUm)
                .outputIfSet("--report", report).extra(extra);
    }

    public static void preprocess(String tomogram, String outBinary, String voxelUm, String report, ProgressListener p) {
        preprocessArgs(tomogram, outBinary, voxelUm, report, "").run(p);
    }

    public static ArgList distanceMapArgs(String binary, String outDistance, String voxelUm) {
        return ArgList.of("distance-map").input("binary", binary).out(outDistance).voxelIfSet("--voxel-um", voxelUm);
    }

    public static void distanceMap(String binary, String outDistance, String voxelUm, ProgressListener p) {
        distanceMapArgs(binary, outDistance, voxelUm).run(p);
    }

    /** @param hUm watershed h in um, NaN for 0.3 x the estimated bead radius */
    public static ArgList watershedArgs(String distance, String outLabels, double hUm, double beadRadiusUm,
            String voxelUm) {
        return ArgList.of("watershed").input("distance", distance).out(outLabels).positiveIfSet("--h-um", hUm)
                .positiveIfSet("--bead-radius-um", beadRadiusUm).voxelIfSet("--voxel-um", voxelUm);
    }

    public static void watershed(String distance, String outLabels, double hUm, ProgressListener p) {
        watershedArgs(distance, outLabels, hUm, Double.NaN, "").run(p);
    }

    /**
     * @param distance the distance map ("" to recompute it from the labels)
     * @param gray the tomograph to refine on ("" for the detection-scale fit)
     * @param container a container JSON that excludes the wall from the refinement ("" for none)
     */
    public static ArgList fitSpheresArgs(String labels, String outCsv, String distance, String gray, double hUm,
            String container, String voxelUm) {
        return ArgList.of("fit-spheres").input("labels", labels).out(outCsv).inputIfSet("--distance", distance)
                .inputIfSet("--gray", gray).positiveIfSet("--h-um", hUm).inputIfSet("--container", container)
                .voxelIfSet("--voxel-um", voxelUm);
    }

    public static void fitSpheres(String labels, String outCsv, String distance, String gray, ProgressListener p) {
        fitSpheresArgs(labels, outCsv, distance, gray, Double.NaN, "", "").run(p);
    }

    /** merge-spheres LABELS.tif --beads BEADS.csv --out OUT.csv [--distance D.tif] */
    public static ArgList mergeArgs(String labels, String beads, String outCsv, String distance) {
        return ArgList.of(MERGE_COMMAND).input("labels", labels).inputIfSet("--beads", beads).out(outCsv)
                .inputIfSet("--distance", distance);
    }

    /** refine BEADS.csv --gray TOMOGRAM --out OUT.csv [--container C.json] [--voxel-um S] */
    public static ArgList optimizeArgs(String beads, String gray, String outCsv, String container, String voxelUm) {
        return ArgList.of(REFINE_COMMAND).input("beads", beads).inputIfSet("--gray", gray).out(outCsv)
                .inputIfSet("--container", container).voxelIfSet("--voxel-um", voxelUm);
    }
}
