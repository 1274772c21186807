package org.tomodem.ij;

import java.io.IOException;

import org.tomodem.core.Detection;

/**
 * Plugins&gt;TomoDEM&gt;Optimize Spheres...: re-fits every bead of a list to the full-resolution
 * gray tomograph (native {@value Detection#REFINE_COMMAND}: robust Levenberg-Marquardt on the
 * blurred-ball model, docs/detection.md), shown as the table "Beads".
 *
 * <pre>
 *   run("Optimize Spheres", "beads=/d/beads.csv gray=/d/scan.tif output=/d/refined.csv container=[] voxel_size=[]");
 * </pre>
 */
public class OptimizeSpheres extends TomoDEMCommand {
    @Override
    String title() {
        return "Optimize Spheres";
    }

    @Override
    void fields(CommandDialog d) {
        d.file("Beads CSV", "").file("Gray tomograph", "").file("Output beads.csv", "")
                .file("Container JSON to exclude the wall (optional)", "").text("Voxel_size (um; blank = file)", "");
    }

    @Override
    void execute(CommandDialog d, ImageJProgress p) throws IOException {
        Detection.optimizeArgs(d.string("beads"), d.string("gray"), d.string("output"), d.string("container"),
                d.string("voxel_size")).run(p);
        Results.showBeads(d.string("output"));
    }
}
