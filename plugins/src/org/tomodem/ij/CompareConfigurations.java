package org.tomodem.ij;

import ij.gui.Plot;

import java.io.File;
import java.io.IOException;
import java.nio.file.Paths;
import java.util.List;
import java.util.Map;

import org.tomodem.core.Analysis;

/**
 * Plugins&gt;TomoDEM&gt;Compare Configurations...: pairs two bead lists and reports eta_um
 * (eq. 7 of the paper) and the displacement statistics (tomodem compare): the summary as the
 * table "Compare", the pairs as "Pairs", and the displacement histogram (Fig. 13) as a Plot
 * of the counts compare wrote.
 *
 * <pre>
 *   run("Compare Configurations", "reference=/d/after.csv other=/d/sim/final.csv pair=position json=/d/compare.json pairs=/d/pairs.csv");
 * </pre>
 */
public class CompareConfigurations extends TomoDEMCommand {
    @Override
    String title() {
        return "Compare Configurations";
    }

    @Override
    void fields(CommandDialog d) {
        d.file("Reference beads CSV", "").file("Other beads CSV", "").choice("Pair beads by", Analysis.PAIRINGS, "position")
                .file("Json summary to write", "").file("Pairs CSV to write (optional)", "");
    }

    @Override
    void execute(CommandDialog d, ImageJProgress p) throws IOException {
        String json = d.string("json");
        if (json.isEmpty()) {
            json = new File(new File(d.string("other")).getAbsoluteFile().getParentFile(), "compare.json").getPath();
        }
        Analysis.compare(d.string("reference"), d.string("other"), d.string("pair"), json, d.string("pairs"), p);
        Map<String, Object> o = Results.showJson(Paths.get(json), "Compare");
        if (!d.string("pairs").isEmpty()) Results.showCsv(Paths.get(d.string("pairs")), "Pairs");
        Object h = o.get("histogram");
        if (h instanceof Map && ((Map<?, ?>) h).get("counts") instanceof List) {
            List<?> counts = (List<?>) ((Map<?, ?>) h).get("counts");
            Object w = ((Map<?, ?>) h).get("bin_width_um");
            double width = w instanceof Double ? (Double) w : 1;
            double[] x = new double[counts.size()], y = new double[counts.size()];
            for (int k = 0; k < x.length; k++) {
                x[k] = (k + 0.5) * width;  // the bin centres of the counts compare wrote
                y[k] = counts.get(k) instanceof Double ? (Double) counts.get(k) : 0;
            }
            Plot plot = new Plot("Displacement histogram", "displacement (um)", "beads");
            plot.add("bar", x, y);
            plot.setLimitsToFit(false);
            plot.show();
        }
    }
}
