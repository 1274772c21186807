package org.tomodem.ij;

import ij.ImagePlus;

import java.io.IOException;
import java.nio.file.Paths;

import org.tomodem.core.BeadList;
import org.tomodem.core.ContainerFit;
import org.tomodem.ij.edit.BeadOverlay;

/**
 * Plugins&gt;TomoDEM&gt;Fit Container...: cylinder, bottom plane and hole fitted to the beads
 * that touch them (tomodem fit-container); the container JSON as the table "Container", and
 * its circle drawn over the tomograph if that is open.
 *
 * <pre>
 *   run("Fit Container", "beads=/d/beads.csv output=/d/container.json image=[] hole_radius=0 residuals=[]");
 * </pre>
 */
public class FitContainer extends TomoDEMCommand {
    @Override
    String title() {
        return "Fit Container";
    }

    @Override
    void fields(CommandDialog d) {
        d.file("Beads CSV", "").file("Output container.json", "").file("Image: tomograph for the wall estimate (optional)", "")
                .number("Hole_radius to write (0 = fit it)", 0, 3, "um").file("Residuals CSV (optional)", "");
    }

    @Override
    void execute(CommandDialog d, ImageJProgress p) throws IOException {
        String image = d.string("image");
        ContainerFit.args(d.string("beads"), d.string("output"), image, d.numberOrAuto("hole_radius"),
                d.string("residuals")).run(p);
        Results.showJson(Paths.get(d.string("output")), "Container");
        ImagePlus imp = Results.openImageOf(image);
        if (imp != null) {
            BeadList beads = BeadList.read(Paths.get(d.string("beads")));
            imp.setOverlay(BeadOverlay.build(imp, beads.beads(), null,
                    BeadOverlay.Cylinder.read(Paths.get(d.string("output"))), false));
        }
    }
}
