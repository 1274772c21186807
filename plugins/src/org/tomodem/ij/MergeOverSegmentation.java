package org.tomodem.ij;

import java.io.IOException;

import org.tomodem.core.Detection;

/**
 * Plugins&gt;TomoDEM&gt;Merge Over-segmentation...: merges adjacent regions whose union is one
 * sphere (native {@value Detection#MERGE_COMMAND}), shown as the table "Beads". Fit Spheres
 * already merges; this runs the merge alone, e.g. after editing the labels.
 *
 * <pre>
 *   run("Merge Over-segmentation", "labels=/d/labels.tif beads=/d/beads.csv output=/d/merged.csv distance=[]");
 * </pre>
 */
public class MergeOverSegmentation extends TomoDEMCommand {
    @Override
    String title() {
        return "Merge Over-segmentation";
    }

    @Override
    void fields(CommandDialog d) {
        d.file("Labels", "").file("Beads CSV (optional)", "").file("Output beads.csv", "")
                .file("Distance map (optional)", "");
    }

    @Override
    void execute(CommandDialog d, ImageJProgress p) throws IOException {
        Detection.mergeArgs(d.string("labels"), d.string("beads"), d.string("output"), d.string("distance")).run(p);
        Results.showBeads(d.string("output"));
    }
}
