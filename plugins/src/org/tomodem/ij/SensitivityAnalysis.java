package org.tomodem.ij;

import ij.gui.Plot;

import java.io.IOException;
import java.nio.file.Path;
import java.nio.file.Paths;

import org.tomodem.core.Analysis;
import org.tomodem.core.CsvTable;

/**
 * Plugins&gt;TomoDEM&gt;Sensitivity Analysis...: the paper's perturbation study (Sec. V):
 * types I, II, III over a range of eps with replicates (tomodem sensitivity); runs.csv as the
 * table "Sensitivity", and eta against eps (Fig. 16) and energy against eps (Fig. 17) as Plots,
 * one series per type, points as runs.csv lists them.
 *
 * <pre>
 *   run("Sensitivity Analysis", "scene=/d/scene.json types=I,II,III eps_from=10 eps_to=100 eps_step=5 replicates=2 output=/d/sens");
 * </pre>
 */
public class SensitivityAnalysis extends TomoDEMCommand {
    @Override
    String title() {
        return "Sensitivity Analysis";
    }

    @Override
    void fields(CommandDialog d) {
        d.file("Scene JSON", "").text("Types (comma list of I, II, III)", "I,II,III").number("Eps_from", 10, 3, "um")
                .number("Eps_to", 100, 3, "um").number("Eps_step", 5, 3, "um").integer("Replicates", 2, "")
                .folder("Output folder", "");
    }

    @Override
    void execute(CommandDialog d, ImageJProgress p) throws IOException {
        Analysis.sensitivityArgs(d.string("scene"), d.string("types"), d.number("eps_from"), d.number("eps_to"),
                d.number("eps_step"), (int) d.integer("replicates"), d.string("output")).run(p);
        Path runs = Paths.get(d.string("output"), "runs.csv");
        Results.showCsv(runs, "Sensitivity");
        CsvTable t = CsvTable.read(runs);
        plotByType(t, "eta_final_um", "eta against epsilon", "eta_final (um)").show();
        plotByType(t, "energy_J", "energy against epsilon", "E (J)").show();
    }

    private static Plot plotByType(CsvTable t, String column, String title, String yLabel) {
        Plot plot = new Plot(title, "epsilon (um)", yLabel);
        String[] types = t.texts("type");
        double[] eps = t.numbers("eps_um");
        double[] y = t.numbers(column);
        java.awt.Color[] colours = {java.awt.Color.BLUE, java.awt.Color.RED, new java.awt.Color(0, 140, 0)};
        StringBuilder legend = new StringBuilder();
        int series = 0;
        for (String type : Analysis.TYPES) {
            int n = 0;
            for (String s : types) if (s.equals(type)) n++;
            if (n == 0) continue;
            double[] xs = new double[n], ys = new double[n];
            for (int i = 0, j = 0; i < types.length; i++) {
                if (types[i].equals(type)) {
                    xs[j] = eps[i];
                    ys[j++] = y[i];
                }
            }
            plot.setColor(colours[series++ % colours.length]);
            plot.add("circle", xs, ys);
            legend.append(legend.length() == 0 ? "" : "\t").append("type ").append(type);
        }
        plot.setColor(java.awt.Color.BLACK);
        if (series > 0) plot.addLegend(legend.toString());
        plot.setLimitsToFit(false);
        return plot;
    }
}
