package org.tomodem.core;

/**
 * The whole detection chain in one call ({@code tomodem segment}): tomograph -> bead CSV of the
 * contract, every estimate in the report, the stage images on request. The core estimates
 * every parameter from the image; each Options field overrides one.
 *
 * <pre>
 *   Segmentation.Options o = new Segmentation.Options();
 *   o.report = "out/report.json";
 *   Segmentation.segment("scan.tif", "out/beads.csv", o, listener);
 * </pre>
 */
public final class Segmentation {
    private Segmentation() {}

    /** What a person may override; the defaults leave everything to the core's estimates. */
    public static final class Options {
        /** "" to use the TIFF calibration, "S" or "SX,SY,SZ" um. */
        public String voxelUm = "";
        /** Detect at 1/K scale; 0 for automatic. */
        public int downsample = 0;
        /** 0 for all cores. */
        public int threads = 0;
        /** The report JSON, "" for none. */
        public String report = "";
        /** Folder for binary.tif, distance.tif, labels.tif, "" for none. */
        public String stagesOut = "";
        /** Keep the detection-scale fit. */
        public boolean noRefine = false;
        /** Bead radius override in um, NaN to estimate it. */
        public double beadRadiusUm = Double.NaN;
        /** Watershed h override in um, NaN to estimate it. */
        public double hUm = Double.NaN;
        /** Further CLI options, as typed after {@code tomodem segment} ("--no-wall --threshold 90"). */
        public String extra = "";
    }

    public static ArgList args(String tomogram, String outCsv, Options o) {
        if (o == null) o = new Options();
        return ArgList.of("segment").input("tomogram", tomogram).out(outCsv).voxelIfSet("--voxel-um", o.voxelUm)
                .integerIfAtLeast("--downsample", o.downsample, 1).integerIfAtLeast("--threads", o.threads, 1)
                .outputIfSet("--report", o.report).outputDirIfSet("--stages-out", o.stagesOut)
                .flag("--no-refine", o.noRefine).positiveIfSet("--bead-radius-um", o.beadRadiusUm)
                .positiveIfSet("--h-um", o.hUm).extra(o.extra);
    }

    public static void segment(String tomogram, String outCsv, Options o, ProgressListener p) {
        args(tomogram, outCsv, o).run(p);
    }
}
