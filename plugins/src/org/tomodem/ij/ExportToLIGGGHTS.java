package org.tomodem.ij;

import ij.IJ;

import java.io.File;
import java.io.IOException;

import org.tomodem.core.Export;

/**
 * Plugins&gt;TomoDEM&gt;Export to LIGGGHTS...: a scene as a LIGGGHTS input deck with the same
 * contact law (tomodem export-liggghts), for scenes larger than a workstation runs; the files
 * written are listed in the Log.
 *
 * <pre>
 *   run("Export to LIGGGHTS", "scene=/d/scene.json output=/d/liggghts");
 * </pre>
 */
public class ExportToLIGGGHTS extends TomoDEMCommand {
    @Override
    String title() {
        return "Export to LIGGGHTS";
    }

    @Override
    void fields(CommandDialog d) {
        d.file("Scene JSON", "").folder("Output folder", "");
    }

    @Override
    void execute(CommandDialog d, ImageJProgress p) throws IOException {
        Export.liggghtsArgs(d.string("scene"), d.string("output")).run(p);
        String[] files = new File(d.string("output")).list();
        if (files != null) {
            java.util.Arrays.sort(files);
            IJ.log("Export to LIGGGHTS wrote " + d.string("output") + ": " + String.join(", ", files));
        }
    }
}
