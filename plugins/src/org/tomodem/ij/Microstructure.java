package org.tomodem.ij;

import java.io.IOException;
import java.nio.file.Path;
import java.nio.file.Paths;
import java.util.ArrayList;
import java.util.List;

import org.tomodem.core.CsvTable;

/**
 * Plugins&gt;TomoDEM&gt;Microstructure...: radius histogram, packing-fraction profiles and
 * coordination numbers of a packing (tomodem microstructure); summary.json as the table
 * "Microstructure", and each profile and histogram CSV it wrote as a Plot of its columns.
 *
 * <pre>
 *   run("Microstructure", "beads=/d/beads.csv container=/d/container.json output=/d/micro");
 * </pre>
 */
public class Microstructure extends TomoDEMCommand {
    @Override
    String title() {
        return "Microstructure";
    }

    @Override
    void fields(CommandDialog d) {
        d.check("Plots of the profiles", true).file("Beads CSV", "").file("Container JSON", "").folder("Output folder", "");
    }

    @Override
    void execute(CommandDialog d, ImageJProgress p) throws IOException {
        org.tomodem.core.Analysis.microstructureArgs(d.string("beads"), d.string("container"), d.string("output")).run(p);
        Path dir = Paths.get(d.string("output"));
        if (dir.resolve("summary.json").toFile().exists()) Results.showJson(dir.resolve("summary.json"), "Microstructure");
        if (!d.check("plots")) return;
        for (String name : new String[] {"radius_histogram.csv", "profile_axial.csv", "profile_wall.csv"}) {
            Path csv = dir.resolve(name);
            if (!csv.toFile().exists()) continue;
            CsvTable t = CsvTable.read(csv);
            if (t.header().size() < 2) continue;
            List<String> ys = new ArrayList<String>(t.header().subList(1, t.header().size()));
            Results.plotColumns(name.replace(".csv", "").replace('_', ' '), t, t.header().get(0), ys, ys.get(0)).show();
        }
    }
}
