package org.tomodem.ij;

import ij.ImagePlus;

import java.io.IOException;

import org.tomodem.core.BeadList;
import org.tomodem.core.Segmentation;
import org.tomodem.ij.edit.BeadOverlay;

/**
 * Plugins&gt;TomoDEM&gt;Segment Beads...: the whole detection chain in one call (tomodem
 * segment): the bead list as the table "Beads", and the fitted spheres drawn over the
 * tomograph when it is open (or opened with "open"), flagged beads in red.
 *
 * <pre>
 *   run("Segment Beads", "tomogram=/d/scan.tif output=/d/beads.csv voxel_size=[] downsample=0 threads=0 report=/d/report.json stages=[] more=[] refine open");
 * </pre>
 */
public class SegmentBeads extends TomoDEMCommand {
    @Override
    String title() {
        return "Segment Beads";
    }

    @Override
    void fields(CommandDialog d) {
        d.file("Tomogram", "").file("Output beads.csv", "").text("Voxel_size (um: S or SX,SY,SZ; blank = file)", "")
                .file("Report JSON (optional)", "").folder("Stages folder for binary, distance, labels (optional)", "")
                .text("More options (as for tomodem segment)", "").integer("Downsample (0 = automatic)", 0, "")
                .integer("Threads (0 = all cores)", 0, "").check("Refine at full resolution", true)
                .check("Open the tomograph with the beads drawn over it", true);
    }

    @Override
    void execute(CommandDialog d, ImageJProgress p) throws IOException {
        Segmentation.Options o = new Segmentation.Options();
        o.voxelUm = d.string("voxel_size");
        o.downsample = (int) d.integer("downsample");
        o.threads = (int) d.integer("threads");
        o.report = d.string("report");
        o.stagesOut = d.string("stages");
        o.extra = d.string("more");
        o.noRefine = !d.check("refine");
        String tomogram = d.string("tomogram");
        for (String w : Segmentation.segmentAndWarn(tomogram, d.string("output"), o, p)) {
            ij.IJ.log("Segment Beads: warning: " + w);
        }
        BeadList beads = Results.showBeads(d.string("output"));
        ImagePlus imp = Results.openImageOf(tomogram);
        if (imp == null && d.check("open")) imp = Results.openStack(tomogram, p);
        if (imp != null) imp.setOverlay(BeadOverlay.build(imp, beads.beads(), null, null, false));
    }
}
