package org.tomodem.core;

import java.io.IOException;
import java.nio.ByteBuffer;
import java.nio.channels.FileChannel;
import java.nio.charset.StandardCharsets;
import java.nio.file.AtomicMoveNotSupportedException;
import java.nio.file.Files;
import java.nio.file.Path;
import java.nio.file.StandardCopyOption;
import java.nio.file.StandardOpenOption;
import java.util.ArrayList;
import java.util.Collections;
import java.util.HashSet;
import java.util.LinkedHashMap;
import java.util.List;
import java.util.Map;
import java.util.Set;

/**
 * The bead list CSV of CONTRACT.md in Java, for the editor and the tables: header
 * {@code id,x_um,y_um,z_um,r_um,status}, then one bead per line. Reading rejects, naming the
 * file and line, a missing required column, a non-number, a non-finite value, a non-positive
 * radius, a bad status and a duplicate id ("beads.csv line 3: duplicate id 1", as the native
 * reader words it); status may be absent (auto); unknown columns are
 * kept per bead and written back in their order. Writing is atomic (a temporary file in the
 * same folder, flushed to disk, then renamed), so a crash never leaves half a list under the
 * name. The native io module stays the reference reader; this one agrees with it.
 *
 * <pre>
 *   BeadList beads = BeadList.read(Paths.get("beads.csv"));
 *   beads.write(Paths.get("beads_edited.csv"));
 * </pre>
 */
public final class BeadList {
    static final String[] REQUIRED = {"id", "x_um", "y_um", "z_um", "r_um"};

    private final List<Bead> beads;
    /** Optional columns in the order of the file they came from. */
    private final List<String> columns;

    public BeadList(List<Bead> beads, List<String> extraColumns) {
        this.beads = Collections.unmodifiableList(new ArrayList<Bead>(beads));
        this.columns = Collections.unmodifiableList(new ArrayList<String>(extraColumns));
        Set<Long> ids = new HashSet<Long>();
        for (Bead b : beads) {
            if (!ids.add(b.id)) throw new IllegalArgumentException("duplicate bead id " + b.id);
        }
    }

    public List<Bead> beads() {
        return beads;
    }

    public List<String> extraColumns() {
        return columns;
    }

    public int size() {
        return beads.size();
    }

    public static BeadList read(Path path) throws IOException {
        List<String> lines = Files.readAllLines(path, StandardCharsets.UTF_8);
        return parse(lines, path.toString());
    }

    /** Parses the lines of a bead CSV; name is the file in error messages. */
    public static BeadList parse(List<String> lines, String name) {
        if (lines.isEmpty() || lines.get(0).trim().isEmpty()) {
            throw new IllegalArgumentException(name + ": empty file, expected a header id,x_um,y_um,z_um,r_um,status");
        }
        String[] header = split(stripBom(lines.get(0)));
        Map<String, Integer> col = new LinkedHashMap<String, Integer>();
        for (int i = 0; i < header.length; i++) col.put(header[i].trim(), i);
        for (String req : REQUIRED) {
            if (!col.containsKey(req)) {
                throw new IllegalArgumentException(name + " line 1: missing required column " + req
                        + " (header must have id,x_um,y_um,z_um,r_um)");
            }
        }
        Integer statusCol = col.get("status");
        List<String> extra = new ArrayList<String>();
        for (String h : col.keySet()) {
            if (!h.equals("status") && !java.util.Arrays.asList(REQUIRED).contains(h)) extra.add(h);
        }
        List<Bead> out = new ArrayList<Bead>();
        Set<Long> ids = new HashSet<Long>();
        for (int n = 1; n < lines.size(); n++) {
            String line = lines.get(n);
            if (line.trim().isEmpty()) continue;
            String at = name + " line " + (n + 1);
            String[] f = split(line);
            if (f.length != header.length) {
                throw new IllegalArgumentException(at + ": " + f.length + " fields, the header has " + header.length);
            }
            long id;
            try {
                id = Long.parseLong(f[col.get("id")].trim());
            } catch (NumberFormatException e) {
                throw new IllegalArgumentException(at + ": id '" + f[col.get("id")].trim() + "' is not an integer");
            }
            if (id <= 0) throw new IllegalArgumentException(at + ": id " + id + " is not positive");
            if (!ids.add(id)) throw new IllegalArgumentException(at + ": duplicate id " + id);
            double x = number(f[col.get("x_um")], "x_um", at);
            double y = number(f[col.get("y_um")], "y_um", at);
            double z = number(f[col.get("z_um")], "z_um", at);
            double r = number(f[col.get("r_um")], "r_um", at);
            if (r <= 0) throw new IllegalArgumentException(at + ": r_um " + f[col.get("r_um")].trim() + " is not positive");
            String status = statusCol == null ? Bead.AUTO : f[statusCol].trim();
            if (status.isEmpty()) status = Bead.AUTO;
            if (!Bead.isStatus(status)) {
                throw new IllegalArgumentException(at + ": status '" + status
                        + "' is not one of auto, merged, split, manual, flagged");
            }
            Map<String, String> values = new LinkedHashMap<String, String>();
            for (String e : extra) {
                String v = f[col.get(e)].trim();
                if (!v.isEmpty()) values.put(e, v);
            }
            out.add(new Bead(id, x, y, z, r, status, values));
        }
        return new BeadList(out, extra);
    }

    /**
     * The CSV text: required columns and status, then the optional columns of the file read
     * (kept even when an edit emptied them, so a person's columns stay), then any other
     * optional column a bead has.
     */
    public String format() {
        List<String> used = new ArrayList<String>(columns);
        for (Bead b : beads) {
            for (String k : b.extra().keySet()) if (!used.contains(k)) used.add(k);
        }
        StringBuilder s = new StringBuilder("id,x_um,y_um,z_um,r_um,status");
        for (String c : used) s.append(',').append(c);
        s.append('\n');
        for (Bead b : beads) {
            s.append(b.id).append(',').append(formatNumber(b.x)).append(',').append(formatNumber(b.y)).append(',')
                    .append(formatNumber(b.z)).append(',').append(formatNumber(b.r)).append(',').append(b.status);
            for (String c : used) s.append(',').append(b.column(c));
            s.append('\n');
        }
        return s.toString();
    }

    /** Writes the list atomically (temp file in the same folder, fsync, rename). */
    public void write(Path path) throws IOException {
        writeAtomically(path, format().getBytes(StandardCharsets.UTF_8));
    }

    /** Writes bytes to path through a temporary file in its folder and an atomic rename. */
    public static void writeAtomically(Path path, byte[] bytes) throws IOException {
        Path abs = path.toAbsolutePath();
        Path dir = abs.getParent();
        if (dir != null) Files.createDirectories(dir);
        Path tmp = Files.createTempFile(dir, "." + abs.getFileName() + ".", ".partial");
        boolean moved = false;
        try {
            try (FileChannel ch = FileChannel.open(tmp, StandardOpenOption.WRITE, StandardOpenOption.TRUNCATE_EXISTING)) {
                ByteBuffer buf = ByteBuffer.wrap(bytes);
                while (buf.hasRemaining()) ch.write(buf);
                ch.force(true);
            }
            try {
                Files.move(tmp, abs, StandardCopyOption.ATOMIC_MOVE, StandardCopyOption.REPLACE_EXISTING);
            } catch (AtomicMoveNotSupportedException e) {
                Files.move(tmp, abs, StandardCopyOption.REPLACE_EXISTING);
            }
            moved = true;
        } finally {
            if (!moved) Files.deleteIfExists(tmp);
        }
    }

    /** Shortest decimal that reads back to the same double, without exponent for ordinary sizes. */
    public static String formatNumber(double v) {
        if (v == Math.rint(v) && Math.abs(v) < 1e15) return String.valueOf((long) v);
        String s = Double.toString(v);
        int e = s.indexOf('E');
        if (e < 0) return s;
        return new java.math.BigDecimal(s).stripTrailingZeros().toPlainString();
    }


    private static double number(String text, String column, String at) {
        String t = text.trim();
        if (t.matches("(?i)[+-]?(nan|inf|infinity)")) {
            throw new IllegalArgumentException(at + ": " + column + " '" + t + "' is not finite");
        }
        // Java's parser also takes hex floats and "1d"/"1f"; a CSV number is plain decimal.
        if (!t.matches("[+-]?(\\d+\\.?\\d*|\\.\\d+)([eE][+-]?\\d+)?")) {
            throw new IllegalArgumentException(at + ": " + column + " '" + t + "' is not a number");
        }
        double v = Double.parseDouble(t);
        if (Double.isInfinite(v)) throw new IllegalArgumentException(at + ": " + column + " '" + t + "' is not finite");
        return v;
    }

    private static String[] split(String line) {
        if (line.endsWith("\r")) line = line.substring(0, line.length() - 1);
        return line.split(",", -1);
    }

    private static String stripBom(String s) {
        return s.startsWith("\uFEFF") ? s.substring(1) : s;
    }
}
