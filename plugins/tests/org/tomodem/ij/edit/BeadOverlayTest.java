package org.tomodem.ij.edit;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertTrue;

import ij.ImagePlus;
import ij.ImageStack;
import ij.gui.Overlay;
import ij.gui.Roi;
import ij.measure.Calibration;
import ij.process.ByteProcessor;

import java.awt.Rectangle;
import java.util.Arrays;
import java.util.Collections;

import org.junit.jupiter.api.Test;

import org.tomodem.core.Bead;

/**
 * The overlay's geometry (issue 8, item 2): a sphere is drawn on exactly the slices whose
 * centre plane z = (k + 0.5) sz crosses it, as its circle cross-section in pixel coordinates
 * um / voxel, coloured by status; the container is one circle per slice.
 */
class BeadOverlayTest {
    private static ImagePlus stack(int nz, double voxel) {
        ImageStack s = new ImageStack(100, 100);
        for (int k = 0; k < nz; k++) s.addSlice(new ByteProcessor(100, 100));
        ImagePlus imp = new ImagePlus("t", s);
        Calibration c = imp.getCalibration();
        c.pixelWidth = c.pixelHeight = c.pixelDepth = voxel;
        c.setUnit("micron");
        return imp;
    }

    @Test
    void aSphereIsDrawnOnTheSlicesItCrossesAsItsCrossSections() {
        ImagePlus imp = stack(20, 2.0);
        Bead b = new Bead(5, 50, 60, 21, 10, Bead.FLAGGED);
        Overlay o = BeadOverlay.build(imp, Collections.singletonList(b), null, null, false);
        // Planes z = 1, 3, ..., 39 um; |z - 21| < 10 for z = 13 .. 29, slices k = 6 .. 14.
        assertEquals(9, o.size());
        assertEquals(7, o.get(0).getPosition());
        assertEquals(15, o.get(8).getPosition());
        for (Roi r : o.toArray()) assertEquals(BeadOverlay.FLAGGED, r.getStrokeColor());
        Roi mid = o.get(4);  // slice k = 10, plane z = 21: the full radius, 5 px about (25, 30) px
        assertEquals(11, mid.getPosition());
        Rectangle.Double bounds = mid.getFloatBounds();
        assertEquals(20, bounds.x, 1e-9);
        assertEquals(25, bounds.y, 1e-9);
        assertEquals(10, bounds.width, 1e-9);
        Roi low = o.get(0);  // plane z = 13: radius sqrt(100 - 64) = 6 um = 3 px
        assertEquals(6, low.getFloatBounds().width, 1e-9);
        assertEquals("5", low.getName());
    }

    @Test
    void selectionStatusAndContainerAreDrawnApart() {
        ImagePlus imp = stack(4, 10.0);
        Bead a = new Bead(1, 300, 300, 15, 12, Bead.AUTO);
        Bead m = new Bead(2, 600, 600, 15, 12, Bead.MANUAL);
        BeadOverlay.Cylinder c = new BeadOverlay.Cylinder(new double[] {500, 500, 0}, new double[] {0, 0, 1}, 400);
        Overlay o = BeadOverlay.build(imp, Arrays.asList(a, m), Collections.singletonList(2L), c, true);
        int beads = 0, walls = 0;
        for (Roi r : o.toArray()) {
            if ("container".equals(r.getName())) {
                walls++;
                assertEquals(80, r.getFloatBounds().width, 1e-9);
                assertEquals(10, r.getFloatBounds().x, 1e-9);
            } else {
                beads++;
                assertEquals(r.getName().equals("2") ? BeadOverlay.SELECTED : BeadOverlay.AUTO, r.getStrokeColor());
            }
        }
        assertEquals(4, walls, "one container circle per slice");
        assertEquals(6, beads, "planes z = 5, 15, 25 um cross both beads of radius 12 at z = 15");
        assertTrue(o.getDrawNames());
    }
}
