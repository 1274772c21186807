package org.tomodem.ij.edit;

import java.io.IOException;
import java.nio.file.Path;
import java.util.ArrayDeque;
import java.util.ArrayList;
import java.util.Collections;
import java.util.Deque;
import java.util.LinkedHashMap;
import java.util.List;
import java.util.Locale;
import java.util.Map;

import org.tomodem.core.Bead;
import org.tomodem.core.BeadList;

/**
 * The bead editor's model: the ordered bead list being corrected, the selection, and every
 * edit with its undo and redo. Plain Java with no ImageJ types, so it is tested headless and
 * the overlay, the mouse and keys, the side table and the macro command are views over it.
 *
 * <p>Edits (each journalled, each also a macro command, see {@link Edit#macroOptions}):
 * delete, add, move, resize, set status, merge two beads into one of the same total volume
 * placed at their volume-weighted centre, split one bead into k through a {@link BeadSplitter},
 * re-fit one bead to the gray tomograph through a {@link BeadRefitter}.
 * A hand edit makes the bead "manual", a merge "merged", a split "split"; a bead that stops
 * being flagged loses its flag_reason. After every edit the journal line is on disk
 * ({@link EditJournal}); {@link #restore} replays the lines after the last save, so a crash
 * loses nothing; {@link #save} writes the CSV atomically.
 *
 * Thread-safe: a split or re-fit runs off the event thread, outside the lock, while the view
 * reads the list.
 *
 * <pre>
 *   BeadEditor ed = BeadEditor.open(Paths.get("beads.csv"), true);
 *   ed.delete(812); ed.undo(); ed.merge(3, 4); ed.save();
 * </pre>
 */
public final class BeadEditor {
    /** One applied edit: its action and macro options, and what it changed. */
    public static final class Edit {
        final String action;
        final Map<String, Object> options;
        final Change change;

        Edit(String action, Map<String, Object> options, Change change) {
            this.action = action;
            this.options = options;
            this.change = change;
        }

        public String action() {
            return action;
        }

        /** The options of the Edit Beads macro call that repeats this edit ("action=delete id=812"). */
        public String macroOptions() {
            StringBuilder s = new StringBuilder("action=").append(action);
            for (Map.Entry<String, Object> e : options.entrySet()) {
                Object v = e.getValue();
                String t = v instanceof Double ? BeadList.formatNumber((Double) v) : String.valueOf(v);
                s.append(' ').append(e.getKey()).append('=').append(t);
            }
            return s.toString();
        }
    }

    /** Told after every change of the list or the selection. */
    public interface Listener {
        void changed(BeadEditor editor);
    }

    private final Path source;
    private final List<String> columns;
    private final List<Bead> beads;
    private final Deque<Edit> undo = new ArrayDeque<Edit>();
    private final Deque<Edit> redo = new ArrayDeque<Edit>();
    private final List<Long> selection = new ArrayList<Long>();
    private final List<Listener> listeners = new ArrayList<Listener>();
    private final EditJournal journal;
    private int unsaved;
    private Edit last;

    /**
     * @param source the bead list file edits are saved to (may be null: save needs a path)
     * @param journal the journal file, or null for none
     */
    public BeadEditor(BeadList list, Path source, Path journal) {
        this.source = source;
        this.columns = list.extraColumns();
        this.beads = new ArrayList<Bead>(list.beads());
        this.journal = journal == null ? null : new EditJournal(journal);
    }

    /** Opens a bead list, with its journal beside it if journal is true. */
    public static BeadEditor open(Path csv, boolean journal) throws IOException {
        BeadList list = BeadList.read(csv);
        BeadEditor ed = new BeadEditor(list, csv, journal ? EditJournal.pathFor(csv) : null);
        if (ed.journal != null) ed.journal.continueAfter(EditJournal.read(ed.journal.path()));
        return ed;
    }

    public Path source() {
        return source;
    }

    public Path journalPath() {
        return journal == null ? null : journal.path();
    }

    public void addListener(Listener l) {
        listeners.add(l);
    }

    public void removeListener(Listener l) {
        listeners.remove(l);
    }

    /** The list as it is now. */
    public synchronized BeadList list() {
        return new BeadList(beads, columns);
    }

    /** A copy of the list as it is now (the editor may change it from another thread). */
    public synchronized List<Bead> beads() {
        return Collections.unmodifiableList(new ArrayList<Bead>(beads));
    }

    public synchronized int size() {
        return beads.size();
    }

    /** The bead with this id, or null. */
    public synchronized Bead find(long id) {
        int i = indexOf(id);
        return i < 0 ? null : beads.get(i);
    }

    public synchronized Bead get(long id) {
        int i = indexOf(id);
        if (i < 0) throw new IllegalArgumentException("id: no bead " + id + " in " + name());
        return beads.get(i);
    }

    /** The last edit applied (by a call, undo or redo excluded), or null. */
    public synchronized Edit lastEdit() {
        return last;
    }

    public synchronized boolean canUndo() {
        return !undo.isEmpty();
    }

    public synchronized boolean canRedo() {
        return !redo.isEmpty();
    }

    /** Edits since the last save (undo and redo count). */
    public synchronized int unsavedEdits() {
        return unsaved;
    }

    // ---- selection -----------------------------------------------------------------------

    /** Selects one bead (or none with id 0). */
    public synchronized void select(long id) {
        selection.clear();
        if (id != 0) selection.add(get(id).id);
        fire();
    }

    /** Adds a bead to the selection (for merge), or removes it if already selected. */
    public synchronized void toggleSelection(long id) {
        get(id);
        if (!selection.remove(Long.valueOf(id))) selection.add(id);
        fire();
    }

    public synchronized List<Long> selection() {
        return Collections.unmodifiableList(new ArrayList<Long>(selection));
    }

    /** The first selected bead, or null. */
    public synchronized Bead selected() {
        return selection.isEmpty() ? null : find(selection.get(0));
    }

    /** Selects and returns the next flagged bead after the selected one in list order (wrapping), or null. */
    public synchronized Bead nextFlagged() {
        return stepFlagged(+1);
    }

    public synchronized Bead previousFlagged() {
        return stepFlagged(-1);
    }

    public synchronized int flaggedCount() {
        int n = 0;
        for (Bead b : beads) if (b.isFlagged()) n++;
        return n;
    }

    private Bead stepFlagged(int dir) {
        int n = beads.size();
        if (n == 0) return null;
        Bead cur = selected();
        int start = cur == null ? (dir > 0 ? -1 : n) : indexOf(cur.id);
        for (int s = 1; s <= n; s++) {
            int i = ((start + dir * s) % n + n) % n;
            if (beads.get(i).isFlagged()) {
                select(beads.get(i).id);
                return beads.get(i);
            }
        }
        return null;
    }

    /**
     * The bead whose sphere holds the point (um), nearest centre relative to its radius first;
     * null if none. A click on a slice selects what is drawn under it.
     */
    public synchronized Bead beadAt(double x, double y, double z) {
        Bead best = null;
        double bestRel = Double.POSITIVE_INFINITY;
        for (Bead b : beads) {
            double dx = x - b.x, dy = y - b.y, dz = z - b.z;
            double rel = Math.sqrt(dx * dx + dy * dy + dz * dz) / b.r;
            if (rel <= 1.0 && rel < bestRel) {
                bestRel = rel;
                best = b;
            }
        }
        return best;
    }

    /** The radius of b's circle on the plane z = zPlane (um), or NaN if the plane misses it. */
    public static double sectionRadius(Bead b, double zPlane) {
        double dz = zPlane - b.z;
        double s = b.r * b.r - dz * dz;
        return s > 0 ? Math.sqrt(s) : Double.NaN;
    }

    // ---- edits ---------------------------------------------------------------------------

    public synchronized Edit delete(long id) throws IOException {
        int i = indexOf(get(id).id);
        Map<String, Object> o = options("id", id);
        selection.remove(Long.valueOf(id));
        return apply("delete", o, new Change(one(beads.get(i)), new int[] {i}, none(), new int[0]));
    }

    /** Adds a manual bead at the end of the list with the next free id (or id, if positive and free). */
    public synchronized Edit add(long id, double x, double y, double z, double r) throws IOException {
        long nid = id > 0 ? id : nextId();
        if (find(nid) != null) throw new IllegalArgumentException("id: bead " + nid + " exists already");
        Bead b = new Bead(nid, x, y, z, r, Bead.MANUAL);
        Edit e = apply("add", options("id", nid, "x", x, "y", y, "z", z, "r", r),
                new Change(none(), new int[0], one(b), new int[] {beads.size()}));
        selection.clear();
        selection.add(nid);
        fire();
        return e;
    }

    public synchronized Edit move(long id, double x, double y, double z) throws IOException {
        Bead b = get(id);
        return replace("move", options("id", id, "x", x, "y", y, "z", z), b, manual(b.withCentre(x, y, z, Bead.MANUAL)));
    }

    public synchronized Edit resize(long id, double r) throws IOException {
        Bead b = get(id);
        if (!(r > 0) || Double.isInfinite(r)) throw new IllegalArgumentException("r: radius " + r + " must be > 0");
        return replace("resize", options("id", id, "r", r), b, manual(b.withRadius(r, Bead.MANUAL)));
    }

    /** Sets a bead's status (flagging it, or marking it checked as manual). */
    public synchronized Edit setStatus(long id, String status) throws IOException {
        Bead b = get(id);
        if (!Bead.isStatus(status)) {
            throw new IllegalArgumentException("status: '" + status + "' is not one of auto, merged, split, manual, flagged");
        }
        Bead nb = b.withStatus(status);
        if (!Bead.FLAGGED.equals(status)) nb = nb.withColumn("flag_reason", "");
        return replace("status", options("id", id, "status", status), b, nb);
    }

    /**
     * Merges two beads into one of their total volume at their volume-weighted centre: the
     * merged bead keeps the first id and the first's position in the list, status "merged".
     */
    public synchronized Edit merge(long id, long id2) throws IOException {
        if (id == id2) throw new IllegalArgumentException("id2: cannot merge bead " + id + " with itself");
        Bead a = get(id), b = get(id2);
        double va = a.volume(), vb = b.volume();
        double x = (va * a.x + vb * b.x) / (va + vb);
        double y = (va * a.y + vb * b.y) / (va + vb);
        double z = (va * a.z + vb * b.z) / (va + vb);
        double r = Math.cbrt(a.r * a.r * a.r + b.r * b.r * b.r);
        Bead m = new Bead(a.id, x, y, z, r, Bead.MERGED, a.extra()).withColumn("flag_reason", "");
        int ia = indexOf(id), ib = indexOf(id2);
        int at = ib < ia ? ia - 1 : ia;
        selection.clear();
        selection.add(id);
        return apply("merge", options("id", id, "id2", id2),
                new Change(two(a, b), new int[] {ia, ib}, one(m), new int[] {at}));
    }

    /**
     * Splits bead id into k through the splitter: the first part keeps id, the others take the
     * next free ids; all get status "split". Throws IllegalStateException with the splitter's
     * reason if it cannot run. The splitter runs outside the editor's lock, so the view keeps
     * drawing and reading keys (Esc cancels the native work); an edit of that bead made
     * meanwhile makes the split fail rather than overwrite it.
     */
    public Edit split(long id, int k, BeadSplitter splitter) throws IOException {
        Bead b;
        BeadList snapshot;
        synchronized (this) {
            b = get(id);
            if (k < 2) throw new IllegalArgumentException("k: " + k + " parts; a split needs at least 2");
            String why = splitter == null ? "no splitter is set" : splitter.unavailableReason();
            if (why != null) throw new IllegalStateException("split is unavailable: " + why);
            snapshot = list();
        }
        List<Bead> parts = splitter.split(snapshot, b, k);
        synchronized (this) {
            if (parts == null || parts.size() < 2) {
                throw new IllegalStateException("split of bead " + id + " found " + (parts == null ? 0 : parts.size())
                        + " parts; the bead is left as it was");
            }
            checkUnchanged(b, "split");
            List<Bead> added = new ArrayList<Bead>();
            long next = nextId();
            int i = indexOf(id);
            int[] at = new int[parts.size()];
            for (int p = 0; p < parts.size(); p++) {
                Bead q = parts.get(p);
                long nid = p == 0 ? id : next++;
                Bead nb = new Bead(nid, q.x, q.y, q.z, q.r, Bead.SPLIT, b.extra()).withColumn("flag_reason", "");
                // A part's quality is its own fit's (none if the splitter gives none), not the whole's.
                nb = nb.withColumn("quality", q.extra().containsKey("quality") ? q.column("quality") : "");
                added.add(nb);
                at[p] = i + p;
            }
            selection.clear();
            selection.add(id);
            return apply("split", options("id", id, "k", k), new Change(one(b), new int[] {i}, added, at));
        }
    }

    /**
     * Re-fits bead id to the gray tomograph through the refitter (its centre, radius and
     * quality; status and other columns kept). Like split, the refitter runs outside the lock.
     * Throws IllegalStateException with the reason if it cannot run or the fit failed.
     */
    public Edit refit(long id, BeadRefitter refitter) throws IOException {
        Bead b;
        BeadList snapshot;
        synchronized (this) {
            b = get(id);
            String why = refitter == null ? "no refitter is set" : refitter.unavailableReason();
            if (why != null) throw new IllegalStateException("re-fit is unavailable: " + why);
            snapshot = list();
        }
        Bead f = refitter.refit(snapshot, b);
        synchronized (this) {
            if (f == null) throw new IllegalStateException("the re-fit of bead " + id + " failed; the bead is left as it was");
            checkUnchanged(b, "re-fit");
            Bead nb = new Bead(b.id, f.x, f.y, f.z, f.r, b.status, b.extra());
            if (f.extra().containsKey("quality")) nb = nb.withColumn("quality", f.column("quality"));
            selection.clear();
            selection.add(id);
            return replace("refit", options("id", id), b, nb);
        }
    }

    private void checkUnchanged(Bead before, String what) {
        Bead now = find(before.id);
        if (now == null || !now.equals(before)) {
            throw new IllegalStateException("bead " + before.id + " was edited while its " + what
                    + " ran; the " + what + " is dropped");
        }
    }

    /** Undoes the last edit; false if there is none. */
    public synchronized boolean undo() throws IOException {
        if (undo.isEmpty()) return false;
        Edit e = undo.pop();
        e.change.revert(beads);
        redo.push(e);
        unsaved++;
        log(control("undo"));
        keepSelectionValid();
        fire();
        return true;
    }

    /** Redoes the last undone edit; false if there is none. */
    public synchronized boolean redo() throws IOException {
        if (redo.isEmpty()) return false;
        Edit e = redo.pop();
        e.change.apply(beads);
        undo.push(e);
        unsaved++;
        log(control("redo"));
        keepSelectionValid();
        fire();
        return true;
    }

    /** Saves to the source file (atomically) and marks the journal. */
    public synchronized void save() throws IOException {
        if (source == null) throw new IllegalStateException("save: this bead list has no file; save it under a name");
        saveAs(source);
    }

    /** Saves to path atomically; only a save to the source file marks the journal. */
    public synchronized void saveAs(Path path) throws IOException {
        list().write(path);
        if (source != null && path.toAbsolutePath().normalize().equals(source.toAbsolutePath().normalize())) {
            Map<String, Object> l = control("saved");
            l.put("path", path.toAbsolutePath().toString());
            log(l);
            unsaved = 0;
        }
    }

    /** Journal lines after the last save: edits a crash left unsaved. */
    public synchronized int pendingJournalLines() throws IOException {
        return journal == null ? 0 : pending(EditJournal.read(journal.path())).size();
    }

    /**
     * Replays the journal lines after the last save on this (freshly opened) list, restoring
     * the edits of a session that ended without saving. Returns the number of lines replayed.
     */
    public synchronized int restore() throws IOException {
        if (journal == null) return 0;
        List<Map<String, Object>> lines = pending(EditJournal.read(journal.path()));
        String where = journal.path().toString();
        for (Map<String, Object> l : lines) {
            Object action = l.get("action");
            Object seq = l.get("seq");
            String at = where + " (seq " + (seq instanceof Double ? String.valueOf(((Double) seq).longValue()) : "?") + ")";
            if ("undo".equals(action) || "redo".equals(action)) {
                Deque<Edit> from = "undo".equals(action) ? undo : redo;
                Deque<Edit> to = "undo".equals(action) ? redo : undo;
                if (from.isEmpty()) throw new IllegalArgumentException(at + ": " + action + " with nothing to " + action);
                Edit e = from.pop();
                if ("undo".equals(action)) e.change.revert(beads);
                else e.change.apply(beads);
                to.push(e);
            } else {
                Change c = new Change(EditJournal.beadsFromJson(l.get("removed"), at),
                        EditJournal.intsFromJson(l.get("removed_at"), at), EditJournal.beadsFromJson(l.get("added"), at),
                        EditJournal.intsFromJson(l.get("added_at"), at));
                try {
                    c.apply(beads);
                } catch (IllegalStateException e) {
                    throw new IllegalArgumentException(at + ": " + e.getMessage());
                }
                @SuppressWarnings("unchecked")
                Map<String, Object> o = l.get("options") instanceof Map ? (Map<String, Object>) l.get("options")
                        : new LinkedHashMap<String, Object>();
                undo.push(new Edit(String.valueOf(action), o, c));
                redo.clear();
            }
            unsaved++;
        }
        keepSelectionValid();
        fire();
        return lines.size();
    }

    /** Marks the journal's unsaved lines as given up (a session that starts without restoring them). */
    public synchronized void discardPending() throws IOException {
        if (pendingJournalLines() > 0) log(control("discarded"));
    }

    // ---- internals -----------------------------------------------------------------------

    private Edit replace(String action, Map<String, Object> o, Bead before, Bead after) throws IOException {
        int i = indexOf(before.id);
        return apply(action, o, new Change(one(before), new int[] {i}, one(after), new int[] {i}));
    }

    private Edit apply(String action, Map<String, Object> o, Change c) throws IOException {
        c.apply(beads);
        Edit e = new Edit(action, o, c);
        undo.push(e);
        redo.clear();
        unsaved++;
        last = e;
        Map<String, Object> l = new LinkedHashMap<String, Object>();
        l.put("action", action);
        l.put("options", new LinkedHashMap<String, Object>(o));
        l.put("removed", EditJournal.beadsToJson(c.removed));
        l.put("removed_at", EditJournal.intsToJson(c.removedAt));
        l.put("added", EditJournal.beadsToJson(c.added));
        l.put("added_at", EditJournal.intsToJson(c.addedAt));
        log(l);
        keepSelectionValid();
        fire();
        return e;
    }

    private void log(Map<String, Object> line) throws IOException {
        if (journal != null) journal.append(line);
    }

    private static Map<String, Object> control(String action) {
        Map<String, Object> l = new LinkedHashMap<String, Object>();
        l.put("action", action);
        return l;
    }

    private static List<Map<String, Object>> pending(List<Map<String, Object>> lines) {
        int start = 0;
        for (int i = 0; i < lines.size(); i++) {
            Object a = lines.get(i).get("action");
            if ("saved".equals(a) || "discarded".equals(a)) start = i + 1;
        }
        return lines.subList(start, lines.size());
    }

    private static Bead manual(Bead b) {
        return b.withColumn("flag_reason", "");
    }

    private void keepSelectionValid() {
        for (int i = selection.size() - 1; i >= 0; i--) if (find(selection.get(i)) == null) selection.remove(i);
    }

    private void fire() {
        for (Listener l : new ArrayList<Listener>(listeners)) l.changed(this);
    }

    private int indexOf(long id) {
        for (int i = 0; i < beads.size(); i++) if (beads.get(i).id == id) return i;
        return -1;
    }

    /** One more than the largest id ever in this session, so an undone add's id is not reused. */
    private long nextId() {
        long max = 0;
        for (Bead b : beads) max = Math.max(max, b.id);
        for (Edit e : undo) for (Bead b : e.change.added) max = Math.max(max, b.id);
        for (Edit e : redo) for (Bead b : e.change.added) max = Math.max(max, b.id);
        return max + 1;
    }

    private String name() {
        return source == null ? "the bead list" : source.getFileName().toString();
    }

    private static Map<String, Object> options(Object... kv) {
        Map<String, Object> m = new LinkedHashMap<String, Object>();
        for (int i = 0; i < kv.length; i += 2) {
            Object v = kv[i + 1];
            if (v instanceof Double) {
                double d = (Double) v;
                if (Double.isNaN(d) || Double.isInfinite(d)) {
                    throw new IllegalArgumentException(kv[i] + ": " + d + " is not a finite number");
                }
            }
            m.put(kv[i].toString().toLowerCase(Locale.ROOT), v);
        }
        return m;
    }

    private static List<Bead> one(Bead b) {
        return Collections.singletonList(b);
    }

    private static List<Bead> two(Bead a, Bead b) {
        List<Bead> l = new ArrayList<Bead>();
        l.add(a);
        l.add(b);
        return l;
    }

    private static List<Bead> none() {
        return Collections.emptyList();
    }
}
