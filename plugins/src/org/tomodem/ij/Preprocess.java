package org.tomodem.ij;

import java.io.IOException;

import org.tomodem.core.Detection;

/**
 * Plugins&gt;TomoDEM&gt;Preprocess...: tomograph -> binary 8-bit stack (denoise, per-layer
 * threshold, wall exclusion, clean-up), opened calibrated.
 *
 * <pre>
 *   run("Preprocess", "tomogram=/d/scan.tif output=/d/binary.tif voxel_size=[] report=[] more=[] open");
 * </pre>
 */
public class Preprocess extends TomoDEMCommand {
    @Override
    String title() {
        return "Preprocess";
    }

    @Override
    void fields(CommandDialog d) {
        // A checkbox goes first or after a number: ImageJ reads "key= open" as key's value.
        d.check("Open the result", true).file("Tomogram", "").file("Output binary.tif", "")
                .text("Voxel_size (um: S or SX,SY,SZ; blank = file)", "").file("Report JSON (optional)", "")
                .text("More options (as for tomodem preprocess)", "");
    }

    @Override
    void execute(CommandDialog d, ImageJProgress p) throws IOException {
        Detection.preprocessArgs(d.string("tomogram"), d.string("output"), d.string("voxel_size"), d.string("report"),
                d.string("more")).run(p);
        if (d.check("open")) Results.openStack(d.string("output"), p);
    }
}
