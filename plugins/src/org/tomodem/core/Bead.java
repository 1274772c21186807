package org.tomodem.core;

import java.util.Collections;
import java.util.LinkedHashMap;
import java.util.Map;

/**
 * One bead of the contract's bead list: a positive id, the centre (x, y, z) and radius in
 * micrometres, its status (provenance: auto, merged, split, manual, flagged) and every other
 * column of its line as text (flag_reason, quality, velocities, fixed, ...), kept as read so a
 * round trip through the editor loses nothing. Immutable: edits make new beads.
 */
public final class Bead {
    /** The statuses of CONTRACT.md. */
    public static final String AUTO = "auto", MERGED = "merged", SPLIT = "split", MANUAL = "manual",
            FLAGGED = "flagged";
    static final String[] STATUSES = {AUTO, MERGED, SPLIT, MANUAL, FLAGGED};

    public final long id;
    public final double x, y, z, r;
    public final String status;
    private final Map<String, String> extra;

    public Bead(long id, double x, double y, double z, double r, String status) {
        this(id, x, y, z, r, status, Collections.<String, String>emptyMap());
    }

    public Bead(long id, double x, double y, double z, double r, String status, Map<String, String> extra) {
        if (id <= 0) throw new IllegalArgumentException("bead id " + id + " is not positive");
        for (double v : new double[] {x, y, z, r}) {
            if (Double.isNaN(v) || Double.isInfinite(v)) throw new IllegalArgumentException("bead " + id + ": non-finite value " + v);
        }
        if (r <= 0) throw new IllegalArgumentException("bead " + id + ": radius " + r + " is not positive");
        if (!isStatus(status)) throw new IllegalArgumentException("bead " + id + ": unknown status '" + status + "'");
        this.id = id;
        this.x = x;
        this.y = y;
        this.z = z;
        this.r = r;
        this.status = status;
        this.extra = Collections.unmodifiableMap(new LinkedHashMap<String, String>(extra));
    }

    public static boolean isStatus(String s) {
        for (String t : STATUSES) if (t.equals(s)) return true;
        return false;
    }

    /** The optional columns of this bead, by column name (values as written). */
    public Map<String, String> extra() {
        return extra;
    }

    /** An optional column, or "" if absent. */
    public String column(String name) {
        String v = extra.get(name);
        return v == null ? "" : v;
    }

    public String flagReason() {
        return column("flag_reason");
    }

    public boolean isFlagged() {
        return FLAGGED.equals(status);
    }

    public double volume() {
        return 4.0 / 3.0 * Math.PI * r * r * r;
    }

    public Bead withCentre(double nx, double ny, double nz, String newStatus) {
        return new Bead(id, nx, ny, nz, r, newStatus, extra);
    }

    public Bead withRadius(double nr, String newStatus) {
        return new Bead(id, x, y, z, nr, newStatus, extra);
    }

    public Bead withStatus(String newStatus) {
        return new Bead(id, x, y, z, r, newStatus, extra);
    }

    public Bead withId(long newId) {
        return new Bead(newId, x, y, z, r, status, extra);
    }

    /** This bead with one optional column set ("" removes it). */
    public Bead withColumn(String name, String value) {
        Map<String, String> m = new LinkedHashMap<String, String>(extra);
        if (value == null || value.isEmpty()) m.remove(name);
        else m.put(name, value);
        return new Bead(id, x, y, z, r, status, m);
    }

    @Override
    public boolean equals(Object o) {
        if (!(o instanceof Bead)) return false;
        Bead b = (Bead) o;
        return id == b.id && Double.compare(x, b.x) == 0 && Double.compare(y, b.y) == 0 && Double.compare(z, b.z) == 0
                && Double.compare(r, b.r) == 0 && status.equals(b.status) && extra.equals(b.extra);
    }

    @Override
    public int hashCode() {
        return Long.hashCode(id) * 31 + Double.hashCode(x + 7 * y + 13 * z + 17 * r);
    }

    @Override
    public String toString() {
        return "bead " + id + " (" + x + ", " + y + ", " + z + ") r " + r + " " + status;
    }
}
