package org.tomodem.core;

import java.io.IOException;
import java.nio.charset.StandardCharsets;
import java.nio.file.Files;
import java.nio.file.Path;
import java.nio.file.Paths;
import java.util.ArrayList;
import java.util.List;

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

    /**
     * Runs the chain and returns the report's warnings (for example: beads under 8 voxels
     * of radius at the detection scale), which the core also prints on stderr, where an
     * ImageJ user never looks. Without a report path in the options a temporary report is
     * written and removed.
     */
    public static List<String> segmentAndWarn(String tomogram, String outCsv, Options o, ProgressListener p)
            throws IOException {
        return segmentAndWarn(tomogram, outCsv, o, p, null);
    }

    /** The same, with the temporary report in {@code tempDir} (null: the system's temporary folder). */
    static List<String> segmentAndWarn(String tomogram, String outCsv, Options o, ProgressListener p, Path tempDir)
            throws IOException {
        if (o == null) o = new Options();
        Path temp = null;
        String report = o.report;
        if (report == null || report.trim().isEmpty()) {
            temp = tempDir == null ? Files.createTempFile("tomodem-segment-", ".json")
                    : Files.createTempFile(tempDir, "tomodem-segment-", ".json");
            report = temp.toString();
        }
        Options run = copy(o);
        run.report = report;
        try {
            args(tomogram, outCsv, run).run(p);
            return warnings(new String(Files.readAllBytes(Paths.get(report)),
                    StandardCharsets.UTF_8), report);
        } finally {
            if (temp != null) Files.deleteIfExists(temp);
        }
    }

    /** The "warnings" array of a segment report, empty when it has none. */
    public static List<String> warnings(String reportJson, String source) {
        List<String> out = new ArrayList<>();
        Object w = Json.object(reportJson, source).get("warnings");
        if (w instanceof List) for (Object x : (List<?>) w) out.add(String.valueOf(x));
        return out;
    }

    private static Options copy(Options o) {
        Options c = new Options();
        c.voxelUm = o.voxelUm; c.downsample = o.downsample; c.threads = o.threads; c.report = o.report;
        c.stagesOut = o.stagesOut; c.noRefine = o.noRefine; c.beadRadiusUm = o.beadRadiusUm; c.hUm = o.hUm;
        c.extra = o.extra;
        return c;
    }
}
