package org.tomodem.ij;

import java.io.IOException;

import org.tomodem.core.Detection;

/**
 * Plugins&gt;TomoDEM&gt;Distance Map...: binary stack -> exact Euclidean distance map in um
 * (32-bit float, calibrated), opened. Its macro name keeps the dots: ImageJ's own
 * Process&gt;Binary&gt;Distance Map holds "Distance Map".
 *
 * <pre>
 *   run("Distance Map...", "binary=/d/binary.tif output=/d/distance.tif voxel_size=[] open");
 * </pre>
 */
public class DistanceMap extends TomoDEMCommand {
    @Override
    String title() {
        return "Distance Map";
    }

    @Override
    void fields(CommandDialog d) {
        d.check("Open the result", true).file("Binary stack", "").file("Output distance.tif", "")
                .text("Voxel_size (um; blank = file)", "");
    }

    @Override
    void execute(CommandDialog d, ImageJProgress p) throws IOException {
        Detection.distanceMap(d.string("binary"), d.string("output"), d.string("voxel_size"), p);
        if (d.check("open")) Results.openStack(d.string("output"), p);
    }
}
