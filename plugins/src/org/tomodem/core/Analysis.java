package org.tomodem.core;

/**
 * Comparing configurations and the paper's sensitivity analysis: {@code tomodem compare}
 * (eta_um of eq. 7, displacement statistics, pairs), {@code perturb} (types I, II, III),
 * {@code sensitivity} (runs.csv over types, eps and replicates) and {@code microstructure}
 * (radius histogram, packing-fraction profiles, coordination).
 *
 * <pre>
 *   Analysis.compare("after.csv", "sim/final.csv", "position", "cmp.json", "pairs.csv", null);
 * </pre>
 */
public final class Analysis {
    public static final String[] PAIRINGS = {"position", "id"};
    public static final String[] TYPES = {"I", "II", "III"};

    private Analysis() {}

    public static ArgList compareArgs(String reference, String other, String pair, String json, String pairs) {
        return ArgList.of("compare").input("reference", reference).input("other", other)
                .choice("--pair", pair, PAIRINGS).outputIfSet("--json", json).outputIfSet("--pairs", pairs);
    }

    public static void compare(String reference, String other, String pair, String json, String pairs,
            ProgressListener p) {
        compareArgs(reference, other, pair, json, pairs).run(p);
    }

    public static ArgList perturbArgs(String beads, String type, double epsUm, long seed, String outCsv) {
        return ArgList.of("perturb").input("beads", beads).choice("--type", type, TYPES)
                .nonNegativeIfSet("--eps-um", require(epsUm, "--eps-um")).integer("--seed", seed, 0).out(outCsv);
    }

    /**
     * @param types a comma list of I, II, III
     * @param epsFrom first eps in um; epsTo last (included), epsStep > 0
     */
    public static ArgList sensitivityArgs(String scene, String types, double epsFrom, double epsTo, double epsStep,
            int replicates, String outDir) {
        if (types == null || types.trim().isEmpty()) throw new IllegalArgumentException("sensitivity: --type: none given");
        for (String t : types.split(",")) {
            if (!java.util.Arrays.asList(TYPES).contains(t.trim())) {
                throw new IllegalArgumentException("sensitivity: --type '" + t.trim() + "' is not I, II or III");
            }
        }
        for (double v : new double[] {epsFrom, epsTo, epsStep}) {
            if (Double.isNaN(v) || Double.isInfinite(v) || v < 0) {
                throw new IllegalArgumentException("sensitivity: --eps-um " + v + " must be a finite number >= 0");
            }
        }
        if (epsStep <= 0) throw new IllegalArgumentException("sensitivity: eps step " + epsStep + " must be > 0");
        if (epsTo < epsFrom) {
            throw new IllegalArgumentException("sensitivity: eps range " + epsFrom + ":" + epsTo + " runs backwards");
        }
        String range = ArgList.number(epsFrom) + ":" + ArgList.number(epsTo) + ":" + ArgList.number(epsStep);
        return ArgList.of("sensitivity").input("scene", scene).optionIfSet("--type", types.replace(" ", ""))
                .optionIfSet("--eps-um", range).integer("--replicates", replicates, 1).outDir(outDir);
    }

    public static ArgList microstructureArgs(String beads, String container, String outDir) {
        return ArgList.of("microstructure").input("beads", beads).input("container", container).outDir(outDir);
    }

    private static double require(double v, String key) {
        if (Double.isNaN(v)) throw new IllegalArgumentException(key + ": no value given");
        return v;
    }
}
