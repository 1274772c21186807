package org.tomodem.ij.edit;

import ij.ImagePlus;
import ij.gui.OvalRoi;
import ij.gui.Overlay;
import ij.gui.Roi;
import ij.measure.Calibration;

import java.awt.BasicStroke;
import java.awt.Color;
import java.util.Collection;
import java.util.Collections;
import java.util.Locale;

import org.tomodem.core.Bead;

/**
 * Fitted spheres over the slices of a tomograph (or of any stack on the same grid): on every
 * slice a sphere crosses, its circle cross-section as an OvalRoi with that slice position, so
 * the overlay follows slice changes and zoom as ImageJ draws it. Slice k (0-based, ImageJ's
 * k+1) is the plane z = (k + 0.5) sz and pixel coordinates are um / voxel size (CONTRACT.md:
 * pixel edges on integers). Colour says the status: auto green, merged cyan, split blue,
 * manual yellow, flagged red; selected beads are drawn thick and white. The fitted container
 * is drawn as its circle of radius R about the axis point on each slice (the tilt of a
 * fitted axis is a fraction of a degree, so the ellipse is a circle on screen).
 */
public final class BeadOverlay {
    public static final Color AUTO = new Color(0, 220, 0), MERGED = Color.CYAN, SPLIT = new Color(80, 140, 255),
            MANUAL = Color.YELLOW, FLAGGED = Color.RED, SELECTED = Color.WHITE, CONTAINER = Color.ORANGE;

    /** The container as the overlay needs it: a point on the axis, its direction and the radius, um. */
    public static final class Cylinder {
        final double[] point, dir;
        final double radius;

        public Cylinder(double[] point, double[] dir, double radius) {
            this.point = point.clone();
            this.dir = dir.clone();
            this.radius = radius;
        }

        /** Reads axis_point_um, axis_dir and radius_um of a container JSON (CONTRACT.md). */
        public static Cylinder read(java.nio.file.Path json) throws java.io.IOException {
            String where = json.toString();
            java.util.Map<String, Object> o = org.tomodem.core.Json.object(
                    new String(java.nio.file.Files.readAllBytes(json), java.nio.charset.StandardCharsets.UTF_8), where);
            return new Cylinder(org.tomodem.core.Json.vector3(o, "axis_point_um", where),
                    org.tomodem.core.Json.vector3(o, "axis_dir", where), org.tomodem.core.Json.number(o, "radius_um", where));
        }
    }

    private BeadOverlay() {}

    public static Color colour(String status) {
        if (Bead.MERGED.equals(status)) return MERGED;
        if (Bead.SPLIT.equals(status)) return SPLIT;
        if (Bead.MANUAL.equals(status)) return MANUAL;
        if (Bead.FLAGGED.equals(status)) return FLAGGED;
        return AUTO;
    }

    /** Micrometres per unit of the image's calibration (1 for micron, 1000 for mm). */
    static double umPerUnit(Calibration cal) {
        String u = cal.getUnit() == null ? "" : cal.getUnit().toLowerCase(Locale.ROOT);
        if (u.equals("mm") || u.startsWith("milli")) return 1000;
        if (u.equals("nm") || u.startsWith("nano")) return 0.001;
        if (u.equals("m") || u.equals("meter") || u.equals("metre")) return 1e6;
        return 1;
    }

    /** Voxel size in um (x, y, z) of the image; an uncalibrated image counts 1 um per pixel. */
    public static double[] voxelUm(ImagePlus imp) {
        Calibration cal = imp.getCalibration();
        double f = umPerUnit(cal);
        return new double[] {cal.pixelWidth * f, cal.pixelHeight * f, cal.pixelDepth * f};
    }

    /** Builds the overlay of beads (and the container, if not null) for imp. */
    public static Overlay build(ImagePlus imp, Collection<Bead> beads, Collection<Long> selected, Cylinder container,
            boolean ids) {
        if (selected == null) selected = Collections.emptyList();
        double[] s = voxelUm(imp);
        int nz = imp.getStackSize();
        Overlay o = new Overlay();
        for (Bead b : beads) {
            boolean sel = selected.contains(b.id);
            Color c = sel ? SELECTED : colour(b.status);
            int k0 = Math.max(0, (int) Math.ceil((b.z - b.r) / s[2] - 0.5));
            int k1 = Math.min(nz - 1, (int) Math.floor((b.z + b.r) / s[2] - 0.5));
            for (int k = k0; k <= k1; k++) {
                double rs = BeadEditor.sectionRadius(b, (k + 0.5) * s[2]);
                if (Double.isNaN(rs)) continue;
                Roi roi = new OvalRoi((b.x - rs) / s[0], (b.y - rs) / s[1], 2 * rs / s[0], 2 * rs / s[1]);
                roi.setStrokeColor(c);
                roi.setStrokeWidth(sel ? 2.5 : 1);
                if (nz > 1) roi.setPosition(k + 1);
                roi.setName(Long.toString(b.id));
                o.add(roi);
            }
        }
        if (container != null && container.dir[2] != 0) {
            for (int k = 0; k < nz; k++) {
                double t = ((k + 0.5) * s[2] - container.point[2]) / container.dir[2];
                double cx = container.point[0] + t * container.dir[0];
                double cy = container.point[1] + t * container.dir[1];
                double r = container.radius;
                Roi roi = new OvalRoi((cx - r) / s[0], (cy - r) / s[1], 2 * r / s[0], 2 * r / s[1]);
                roi.setStrokeColor(CONTAINER);
                roi.setStroke(new BasicStroke(1.5f, BasicStroke.CAP_BUTT, BasicStroke.JOIN_MITER, 10, new float[] {6, 4}, 0));
                if (nz > 1) roi.setPosition(k + 1);
                roi.setName("container");
                o.add(roi);
            }
        }
        o.drawLabels(ids);
        o.drawNames(ids);
        o.setLabelColor(Color.WHITE);
        o.selectable(false);
        return o;
    }
}
