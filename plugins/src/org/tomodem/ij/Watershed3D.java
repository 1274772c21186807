package org.tomodem.ij;

import java.io.IOException;

import org.tomodem.core.Detection;

/**
 * Plugins&gt;TomoDEM&gt;Watershed 3D...: distance map -> labels (flooding from the h-maxima),
 * opened calibrated.
 *
 * <pre>
 *   run("Watershed 3D", "distance=/d/distance.tif output=/d/labels.tif h_um=0 bead_radius=0 voxel_size=[] open");
 * </pre>
 */
public class Watershed3D extends TomoDEMCommand {
    @Override
    String title() {
        return "Watershed 3D";
    }

    @Override
    void fields(CommandDialog d) {
        d.file("Distance map", "").file("Output labels.tif", "").text("Voxel_size (um; blank = file)", "")
                .number("H_um (0 = 0.3 x bead radius)", 0, 3, "um").number("Bead_radius (0 = estimate)", 0, 3, "um")
                .check("Open the result", true);
    }

    @Override
    void execute(CommandDialog d, ImageJProgress p) throws IOException {
        Detection.watershedArgs(d.string("distance"), d.string("output"), d.numberOrAuto("h_um"),
                d.numberOrAuto("bead_radius"), d.string("voxel_size")).run(p);
        if (d.check("open")) Results.openStack(d.string("output"), p);
    }
}
