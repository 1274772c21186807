package org.tomodem.ij.edit;

import java.io.FileOutputStream;
import java.io.IOException;
import java.nio.charset.StandardCharsets;
import java.nio.file.Files;
import java.nio.file.Path;
import java.nio.file.Paths;
import java.util.ArrayList;
import java.util.LinkedHashMap;
import java.util.List;
import java.util.Map;

import org.tomodem.core.Bead;
import org.tomodem.core.Json;

/**
 * The editor's journal, {@code <name>.edits.jsonl} beside the bead list {@code <name>.csv}
 * (CONTRACT.md): one JSON object per line, appended, flushed and synced to disk after every
 * edit, so a crash loses at most the edit under way. Lines:
 * <pre>
 *   {"seq":1,"action":"delete","id":812,"removed":[{bead}],"removed_at":[40],"added":[],"added_at":[]}
 *   {"seq":2,"action":"undo"}   {"seq":3,"action":"redo"}
 *   {"seq":4,"action":"saved","path":"/data/beads.csv"}
 * </pre>
 * Every edit line carries the beads it removed and added, so replay needs no native code (a
 * split replays its stored result). A "saved" line marks that the list file holds everything
 * above it; restoring replays only the lines after the last one.
 */
public final class EditJournal {
    private final Path path;
    private long seq;

    EditJournal(Path path) {
        this.path = path;
    }

    /** The journal of a bead list: beads.csv -> beads.edits.jsonl in the same folder. */
    public static Path pathFor(Path beadsCsv) {
        String name = beadsCsv.getFileName().toString();
        String base = name.toLowerCase(java.util.Locale.ROOT).endsWith(".csv") ? name.substring(0, name.length() - 4) : name;
        Path dir = beadsCsv.toAbsolutePath().getParent();
        return dir == null ? Paths.get(base + ".edits.jsonl") : dir.resolve(base + ".edits.jsonl");
    }

    public Path path() {
        return path;
    }

    /** Appends one line and forces it to disk. */
    void append(Map<String, Object> line) throws IOException {
        Map<String, Object> l = new LinkedHashMap<String, Object>();
        l.put("seq", ++seq);
        l.putAll(line);
        byte[] bytes = (Json.write(l) + "\n").getBytes(StandardCharsets.UTF_8);
        try (FileOutputStream out = new FileOutputStream(path.toFile(), true)) {
            out.write(bytes);
            out.flush();
            out.getFD().sync();
        }
    }

    /** The lines of an existing journal (empty if there is none), each parsed. */
    static List<Map<String, Object>> read(Path path) throws IOException {
        List<Map<String, Object>> out = new ArrayList<Map<String, Object>>();
        if (!Files.exists(path)) return out;
        List<String> lines = Files.readAllLines(path, StandardCharsets.UTF_8);
        for (int i = 0; i < lines.size(); i++) {
            String t = lines.get(i).trim();
            if (t.isEmpty()) continue;
            try {
                out.add(Json.object(t, path + ":" + (i + 1)));
            } catch (IllegalArgumentException e) {
                // A crash during the last append can leave half a line: everything before it holds.
                if (i == lines.size() - 1) break;
                throw e;
            }
        }
        return out;
    }

    /** Continues the sequence numbers of an existing journal. */
    void continueAfter(List<Map<String, Object>> lines) {
        for (Map<String, Object> l : lines) {
            Object s = l.get("seq");
            if (s instanceof Double) seq = Math.max(seq, ((Double) s).longValue());
        }
    }

    static Map<String, Object> beadToJson(Bead b) {
        Map<String, Object> m = new LinkedHashMap<String, Object>();
        m.put("id", b.id);
        m.put("x_um", b.x);
        m.put("y_um", b.y);
        m.put("z_um", b.z);
        m.put("r_um", b.r);
        m.put("status", b.status);
        if (!b.extra().isEmpty()) m.put("columns", new LinkedHashMap<String, Object>(b.extra()));
        return m;
    }

    static Bead beadFromJson(Object o, String where) {
        if (!(o instanceof Map)) throw new IllegalArgumentException(where + ": a bead is not a JSON object");
        @SuppressWarnings("unchecked")
        Map<String, Object> m = (Map<String, Object>) o;
        Map<String, String> extra = new LinkedHashMap<String, String>();
        Object cols = m.get("columns");
        if (cols instanceof Map) {
            for (Map.Entry<?, ?> e : ((Map<?, ?>) cols).entrySet()) extra.put(String.valueOf(e.getKey()), String.valueOf(e.getValue()));
        }
        Object status = m.get("status");
        return new Bead((long) Json.number(m, "id", where), Json.number(m, "x_um", where), Json.number(m, "y_um", where),
                Json.number(m, "z_um", where), Json.number(m, "r_um", where), status == null ? Bead.AUTO : status.toString(),
                extra);
    }

    static List<Object> beadsToJson(List<Bead> beads) {
        List<Object> out = new ArrayList<Object>();
        for (Bead b : beads) out.add(beadToJson(b));
        return out;
    }

    static List<Object> intsToJson(int[] at) {
        List<Object> out = new ArrayList<Object>();
        for (int a : at) out.add(a);
        return out;
    }

    static List<Bead> beadsFromJson(Object o, String where) {
        if (!(o instanceof List)) throw new IllegalArgumentException(where + ": expected a list of beads");
        List<Bead> out = new ArrayList<Bead>();
        for (Object e : (List<?>) o) out.add(beadFromJson(e, where));
        return out;
    }

    static int[] intsFromJson(Object o, String where) {
        if (!(o instanceof List)) throw new IllegalArgumentException(where + ": expected a list of positions");
        List<?> l = (List<?>) o;
        int[] out = new int[l.size()];
        for (int i = 0; i < out.length; i++) {
            if (!(l.get(i) instanceof Double)) throw new IllegalArgumentException(where + ": a position is not a number");
            out[i] = ((Double) l.get(i)).intValue();
        }
        return out;
    }
}
