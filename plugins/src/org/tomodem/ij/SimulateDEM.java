package org.tomodem.ij;

import ij.gui.Plot;

import java.io.File;
import java.io.IOException;
import java.nio.file.Path;
import java.nio.file.Paths;
import java.util.Arrays;

import org.tomodem.core.CsvTable;
import org.tomodem.core.Simulation;

/**
 * Plugins&gt;TomoDEM&gt;Simulate DEM...: the paper's protocol (settle with the hole closed, then
 * open) on a scene, made here from beads + container + a Table II preset unless a scene is
 * given (tomodem scene, tomodem simulate). Shows summary.json as the table "Simulation", the
 * final beads as "Final beads", and the energies of energy.csv against time as a Plot.
 *
 * <pre>
 *   run("Simulate DEM", "scene=[] beads=/d/beads.csv container=/d/container.json preset=S4_5 keep_hole seed=1 output=/d/sim threads=0");
 * </pre>
 */
public class SimulateDEM extends TomoDEMCommand {
    @Override
    String title() {
        return "Simulate DEM";
    }

    @Override
    void fields(CommandDialog d) {
        d.file("Scene JSON (blank = make one from the next three)", "").file("Beads CSV", "")
                .file("Container JSON", "").choice("Preset (Table II)", Simulation.PRESETS, "S4_5")
                .check("Keep_hole: the container's hole radius, not the preset's", false)
                .integer("Seed", 1, "").folder("Output folder", "").integer("Threads (0 = all cores)", 0, "");
    }

    @Override
    void execute(CommandDialog d, ImageJProgress p) throws IOException {
        String out = d.string("output");
        String scene = d.string("scene");
        if (scene.isEmpty()) {
            if (out.isEmpty()) throw new IllegalArgumentException("Simulate DEM: output: no folder given");
            scene = new File(out, "scene.json").getPath();
            Simulation.scene(d.string("beads"), d.string("container"), d.string("preset"), scene, d.integer("seed"),
                    d.check("keep_hole"));
        }
        Simulation.simulate(scene, out, (int) d.integer("threads"), p);
        Path dir = Paths.get(out);
        Results.showJson(dir.resolve("summary.json"), "Simulation");
        Results.showCsv(dir.resolve("final.csv"), "Final beads");
        Path energy = dir.resolve("energy.csv");
        if (energy.toFile().exists()) {
            Plot plot = Results.plotColumns("Energy against time", CsvTable.read(energy), "time_s",
                    Arrays.asList("kinetic_J", "elastic_J", "dissipated_J", "potential_J"), "energy (J)");
            plot.show();
        }
    }
}
