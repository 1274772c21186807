package org.tomodem.ij;

import java.io.IOException;

import org.tomodem.core.Detection;

/**
 * Plugins&gt;TomoDEM&gt;Fit Spheres...: labels -> bead list (volume-equivalent spheres, merge,
 * split, flags; with a gray tomograph, the sub-voxel refinement), shown as the table "Beads".
 *
 * <pre>
 *   run("Fit Spheres", "labels=/d/labels.tif output=/d/beads.csv distance=/d/distance.tif gray=[] h_um=0 container=[] voxel_size=[]");
 * </pre>
 */
public class FitSpheres extends TomoDEMCommand {
    @Override
    String title() {
        return "Fit Spheres";
    }

    @Override
    void fields(CommandDialog d) {
        d.file("Labels", "").file("Output beads.csv", "").file("Distance map (optional)", "")
                .file("Gray tomograph to refine on (optional)", "").number("H_um (0 = 0.3 x the largest distance)", 0, 3, "um")
                .file("Container JSON to exclude the wall (optional)", "").text("Voxel_size (um; blank = file)", "");
    }

    @Override
    void execute(CommandDialog d, ImageJProgress p) throws IOException {
        Detection.fitSpheresArgs(d.string("labels"), d.string("output"), d.string("distance"), d.string("gray"),
                d.numberOrAuto("h_um"), d.string("container"), d.string("voxel_size")).run(p);
        Results.showBeads(d.string("output"));
    }
}
