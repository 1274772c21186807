package org.tomodem.ij;

import java.io.File;
import java.io.IOException;

import org.tomodem.core.Phantom;

/**
 * Plugins&gt;TomoDEM&gt;Generate Phantom...: a synthetic tomograph with its ground truth
 * (tomodem phantom); opens the tomograph calibrated and the truth as the table "Beads".
 *
 * <pre>
 *   run("Generate Phantom", "preset=tiny seed=1 output=/tmp/ph voxel_size=0 open");
 * </pre>
 */
public class GeneratePhantom extends TomoDEMCommand {
    @Override
    String title() {
        return "Generate Phantom";
    }

    @Override
    void fields(CommandDialog d) {
        d.choice("Preset", Phantom.PRESETS, "tiny").integer("Seed", 1, "").folder("Output folder", "")
                .number("Voxel_size (0 = the preset's)", 0, 3, "um").check("After_opening state too", false)
                .check("Open the tomograph", true);
    }

    @Override
    void execute(CommandDialog d, ImageJProgress p) throws IOException {
        String out = d.string("output");
        Phantom.generate(d.string("preset"), d.integer("seed"), out, d.numberOrAuto("voxel_size"),
                d.check("after_opening"), p);
        Results.showBeads(new File(out, "truth.csv").getPath());
        if (d.check("open")) Results.openStack(new File(out, "tomogram.tif").getPath(), p);
    }
}
