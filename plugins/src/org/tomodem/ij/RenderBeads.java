package org.tomodem.ij;

import java.io.IOException;

import org.tomodem.core.Export;

/**
 * Plugins&gt;TomoDEM&gt;Render Beads...: the beads rendered into a calibrated stack (tomodem
 * render) on the grid of a tomograph, to compare with the image or view in 3D; opened.
 *
 * <pre>
 *   run("Render Beads", "beads=/d/beads.csv output=/d/render.tif like=/d/scan.tif voxel_size=[] container=[] open");
 * </pre>
 */
public class RenderBeads extends TomoDEMCommand {
    @Override
    String title() {
        return "Render Beads";
    }

    @Override
    void fields(CommandDialog d) {
        d.check("Open the result", true).file("Beads CSV", "").file("Output image.tif", "")
                .file("Like: tomograph whose grid to use (optional)", "").text("Voxel_size (um; blank = the tomograph's)", "")
                .file("Container JSON to draw (optional)", "");
    }

    @Override
    void execute(CommandDialog d, ImageJProgress p) throws IOException {
        Export.renderArgs(d.string("beads"), d.string("output"), d.string("like"), d.string("voxel_size"),
                d.string("container")).run(p);
        if (d.check("open")) Results.openStack(d.string("output"), p);
    }
}
