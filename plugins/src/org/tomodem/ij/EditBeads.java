package org.tomodem.ij;

import ij.IJ;
import ij.ImagePlus;
import ij.Macro;
import ij.WindowManager;
import ij.gui.GenericDialog;
import ij.macro.Interpreter;
import ij.plugin.PlugIn;
import ij.plugin.frame.Recorder;

import java.io.File;
import java.io.IOException;
import java.io.UncheckedIOException;
import java.nio.file.Path;
import java.nio.file.Paths;
import java.util.HashMap;
import java.util.Map;

import org.tomodem.core.Bead;
import org.tomodem.ij.edit.BeadEditor;
import org.tomodem.ij.edit.BeadOverlay;
import org.tomodem.ij.edit.BeadRefitter;
import org.tomodem.ij.edit.BeadSplitter;
import org.tomodem.ij.edit.EditorView;
import org.tomodem.ij.edit.NativeRefitter;
import org.tomodem.ij.edit.NativeSplitter;

/**
 * Plugins&gt;TomoDEM&gt;Edit Beads...: corrects a bead list over its tomograph. From the menu it
 * opens the interactive editor (overlay, mouse, keys, side table "Beads"; see EditorView) on
 * the tomograph; every edit made there is recorded as one Edit Beads call with an action, and
 * those calls replay exactly in batch, on the same session of the same list:
 * <pre>
 *   run("Edit Beads", "beads=/d/beads.csv image=/d/scan.tif");          // open (interactive, or a session in batch)
 *   run("Edit Beads", "beads=/d/beads.csv action=delete id=812");
 *   run("Edit Beads", "beads=/d/beads.csv action=add x=510 y=498 z=700 r=275");
 *   run("Edit Beads", "beads=/d/beads.csv action=move id=5 x=1 y=2 z=3");
 *   run("Edit Beads", "beads=/d/beads.csv action=resize id=5 r=260");
 *   run("Edit Beads", "beads=/d/beads.csv action=merge id=3 id2=4");
 *   run("Edit Beads", "beads=/d/beads.csv action=split id=812 k=2");  // needs image= (the native split); container= helps
 *   run("Edit Beads", "beads=/d/beads.csv action=refit id=5");        // needs image= (the native refine)
 *   run("Edit Beads", "beads=/d/beads.csv action=status id=7 status=manual");
 *   run("Edit Beads", "beads=/d/beads.csv action=undo");   // redo, save, restore, discard, close
 * </pre>
 * Every edit is in the journal {@code <name>.edits.jsonl} beside the list before the call
 * returns; {@code action=restore} replays the edits a crash left unsaved.
 */
public class EditBeads implements PlugIn {
    public static final String TITLE = "Edit Beads";
    static final String[] ACTIONS = {"open", "delete", "add", "move", "resize", "merge", "split", "refit", "status", "undo",
            "redo", "save", "restore", "discard", "close"};

    /** One bead list being edited in this ImageJ, with its view if it has one. */
    static final class Session implements EditorView.Host {
        final BeadEditor editor;
        String image = "";
        String voxelUm = "";
        /** A container JSON: drawn, and given to split and re-fit to keep the wall out ("" for none). */
        String container = "";
        EditorView view;
        /** The list file's modification time when this session last read or wrote it. */
        long stamp;

        Session(BeadEditor editor) {
            this.editor = editor;
            this.stamp = modified(editor.source());
        }

        /** False when another command rewrote the list file since (Segment Beads run again). */
        boolean current() {
            return modified(editor.source()) == stamp;
        }

        @Override
        public void record(BeadEditor ed, String options) {
            if (options.equals("action=save")) stamp = modified(ed.source());
            if (Recorder.record) Recorder.recordString(recorded(ed, options));
        }

        /**
         * The macro line that repeats an edit. A split or re-fit names the tomograph (and the
         * voxel size when one was given), so the line replays in a fresh ImageJ, in batch.
         */
        String recorded(BeadEditor ed, String options) {
            String o = options;
            if ((o.startsWith("action=split ") || o.startsWith("action=refit ")) && !image.isEmpty()) {
                o += " image=[" + new File(image).getAbsolutePath() + "]";
                if (!voxelUm.isEmpty()) o += " voxel_size=[" + voxelUm + "]";
                if (!container.isEmpty()) o += " container=[" + new File(container).getAbsolutePath() + "]";
            }
            return "run(\"" + TITLE + "\", \"beads=[" + ed.source().toAbsolutePath() + "] " + o + "\");\n";
        }

        @Override
        public void error(Throwable t) {
            if (t instanceof UncheckedIOException || t instanceof IOException) t = new IllegalStateException(t.getMessage(), t);
            CommandErrors.report(TITLE, t);
        }

        @Override
        public BeadSplitter splitter() {
            return new NativeSplitter(image, voxelUm, container, new ImageJProgress(TITLE + ": split"));
        }

        @Override
        public BeadRefitter refitter() {
            return new NativeRefitter(image, voxelUm, container, new ImageJProgress(TITLE + ": re-fit"));
        }
    }

    private static final Map<Path, Session> sessions = new HashMap<Path, Session>();

    /** The session of a bead list, for macros: {@code call("org.tomodem.ij.EditBeads.count", path)}. */
    public static String count(String beads) {
        Session s = sessions.get(key(beads));
        return s == null ? "-1" : Integer.toString(s.editor.size());
    }

    /** What the macro recorder holds now ("" when it is not open), for tests and macros. */
    public static String recorded() {
        Recorder r = Recorder.getInstance();
        return r == null ? "" : r.getText();
    }

    /** Flagged beads left in the session of a bead list ("-1" if none is open). */
    public static String flagged(String beads) {
        Session s = sessions.get(key(beads));
        return s == null ? "-1" : Integer.toString(s.editor.flaggedCount());
    }

    @Override
    public void run(String arg) {
        String options = Macro.getOptions();
        try {
            if (options != null && parse(options).containsKey("action")) {
                runAction(options);
            } else {
                open(options != null);
            }
        } catch (IOException | UncheckedIOException e) {
            CommandErrors.report(TITLE, new IllegalStateException(e.getMessage(), e));
        } catch (RuntimeException | UnsatisfiedLinkError | OutOfMemoryError e) {
            if (!CommandErrors.isReportable(e)) throw e;
            CommandErrors.report(TITLE, e);
        }
    }

    private void open(boolean macro) throws IOException {
        GenericDialog gd = new GenericDialog(TITLE);
        ImagePlus current = WindowManager.getCurrentImage();
        gd.addFileField("Beads CSV", IJ.isMacro() ? "" : ij.Prefs.get("tomodem.edit_beads.beads", ""), 40);
        gd.addFileField("Image: tomograph (blank = the current image)", "", 40);
        gd.addStringField("Voxel_size (um; blank = the image's)", "", 12);
        gd.addFileField("Container JSON to draw and to keep the wall out of split / re-fit (optional)", "", 40);
        gd.addChoice("Journal: unsaved edits found", new String[] {"restore", "discard"}, "restore");
        gd.addMessage("Mouse: click selects, drag moves, shift-drag resizes; a: add (click centre, drag radius)\n"
                + "Keys: n/p next/previous flagged, Del delete, m merge two (ctrl-click), s split, r re-fit, f flag,\n"
                + "arrows , . move, [ ] resize, i ids, z undo, y redo, ctrl-s save; Esc cancels a split or re-fit");
        gd.showDialog();
        if (gd.wasCanceled()) return;
        String beads = gd.getNextString().trim();
        String image = gd.getNextString().trim();
        String voxel = gd.getNextString().trim();
        String container = gd.getNextString().trim();
        String journal = gd.getNextChoice();
        if (beads.isEmpty()) throw new IllegalArgumentException(TITLE + ": beads: no file given (beads=...)");
        if (!new File(beads).exists()) throw new IllegalArgumentException(TITLE + ": beads: no such file: " + beads);
        if (!macro) ij.Prefs.set("tomodem.edit_beads.beads", beads);
        Session s = session(beads, journal);
        if (!image.isEmpty()) s.image = image;
        s.voxelUm = voxel;
        s.container = container;
        if (Interpreter.isBatchMode() || GraphicsLess.headless()) return;  // a session without a view replays edits
        ImagePlus imp = image.isEmpty() ? current : Results.openImageOf(image);
        if (imp == null && !image.isEmpty()) imp = Results.openStack(image, new ImageJProgress(TITLE));
        if (imp == null) throw new IllegalArgumentException(TITLE + ": no image is open and none given (image=...)");
        if (s.image.isEmpty()) {
            ij.io.FileInfo fi = imp.getOriginalFileInfo();
            if (fi != null && fi.directory != null && fi.fileName != null) s.image = new File(fi.directory, fi.fileName).getPath();
            else if (imp.getProperty("Info") instanceof String && ((String) imp.getProperty("Info")).startsWith("TomoDEM tomograph: ")) {
                s.image = ((String) imp.getProperty("Info")).split("\n")[0].substring("TomoDEM tomograph: ".length());
            }
        }
        if (s.view != null) s.view.detach();
        BeadOverlay.Cylinder cyl = container.isEmpty() ? null : BeadOverlay.Cylinder.read(Paths.get(container));
        s.view = new EditorView(imp, s.editor, cyl, s);
        s.view.attach();
        Bead first = s.editor.nextFlagged();
        if (first != null) IJ.showStatus(TITLE + ": " + s.editor.flaggedCount() + " flagged beads; n jumps to the next");
    }

    private static Session session(String beads, String journalChoice) throws IOException {
        Path k = key(beads);
        Session s = sessions.get(k);
        if (s != null && (s.current() || s.editor.unsavedEdits() > 0)) return s;
        if (s != null && s.view != null) s.view.detach();
        BeadEditor ed = BeadEditor.open(k, true);
        if (ed.pendingJournalLines() > 0) {
            if ("discard".equals(journalChoice)) ed.discardPending();
            else if ("restore".equals(journalChoice)) {
                int n = ed.restore();
                IJ.log(TITLE + ": restored " + n + " unsaved edits of " + beads + " from " + ed.journalPath());
            }
        }
        s = new Session(ed);
        sessions.put(k, s);
        return s;
    }

    static long modified(Path p) {
        return p == null ? 0 : p.toFile().lastModified();
    }

    private static Path key(String beads) {
        return Paths.get(beads).toAbsolutePath().normalize();
    }

    private void runAction(String options) throws IOException {
        String beads = opt(options, "beads", "").trim();
        if (beads.isEmpty()) throw new IllegalArgumentException(TITLE + ": beads: no file given (beads=...)");
        if (!new File(beads).exists()) throw new IllegalArgumentException(TITLE + ": beads: no such file: " + beads);
        String action = opt(options, "action", "");
        if (!java.util.Arrays.asList(ACTIONS).contains(action)) {
            throw new IllegalArgumentException(TITLE + ": action '" + action + "' is not one of " + String.join(", ", ACTIONS));
        }
        // A macro session never replays a journal by itself: restore is an action of its own.
        Session s = session(beads, "keep");
        String image = opt(options, "image", "").trim();
        if (!image.isEmpty()) s.image = image;
        String voxel = opt(options, "voxel_size", "").trim();
        if (!voxel.isEmpty()) s.voxelUm = voxel;
        String cont = opt(options, "container", "").trim();
        if (!cont.isEmpty()) s.container = cont;
        BeadEditor ed = s.editor;
        switch (action) {
            case "open": break;
            case "delete": ed.delete(id(options, "id")); break;
            case "add": ed.add(optionalId(options), num(options, "x"), num(options, "y"), num(options, "z"), num(options, "r")); break;
            case "move": ed.move(id(options, "id"), num(options, "x"), num(options, "y"), num(options, "z")); break;
            case "resize": ed.resize(id(options, "id"), num(options, "r")); break;
            case "merge": ed.merge(id(options, "id"), id(options, "id2")); break;
            case "split": ed.split(id(options, "id"), (int) id(options, "k"), s.splitter()); break;
            case "refit": ed.refit(id(options, "id"), s.refitter()); break;
            case "status": ed.setStatus(id(options, "id"), opt(options, "status", "")); break;
            case "undo": if (!ed.undo()) throw new IllegalStateException(TITLE + ": nothing to undo"); break;
            case "redo": if (!ed.redo()) throw new IllegalStateException(TITLE + ": nothing to redo"); break;
            case "save": {
                String to = opt(options, "output", "").trim();
                if (to.isEmpty()) ed.save();
                else ed.saveAs(Paths.get(to));
                s.stamp = modified(ed.source());
                break;
            }
            case "restore": IJ.log(TITLE + ": restored " + ed.restore() + " journal lines of " + beads); break;
            case "discard": ed.discardPending(); break;
            case "close": {
                if (s.view != null) s.view.detach();
                sessions.remove(key(beads));
                break;
            }
            default: throw new IllegalStateException(action);
        }
        if (!action.equals("close")) Results.show(Results.beadTable(ed.list()), Results.BEADS);
    }

    /**
     * The options of a macro call as key -> value. Unlike Macro.getValue, a key is only
     * found as a word of its own, never inside a [bracketed] path ("r=" in "[/d/r=5/beads.csv]").
     */
    static Map<String, String> parse(String options) {
        Map<String, String> out = new HashMap<String, String>();
        int i = 0, n = options.length();
        while (i < n) {
            while (i < n && options.charAt(i) == ' ') i++;
            int k = i;
            while (i < n && options.charAt(i) != '=' && options.charAt(i) != ' ') i++;
            String key = options.substring(k, i).toLowerCase(java.util.Locale.ROOT);
            if (i >= n || options.charAt(i) == ' ') {
                if (!key.isEmpty()) out.put(key, "true");
                continue;
            }
            i++;  // '='
            String value;
            if (i < n && options.charAt(i) == '[') {
                int end = options.indexOf(']', i);
                if (end < 0) end = n;
                value = options.substring(i + 1, end);
                i = Math.min(n, end + 1);
            } else {
                int end = options.indexOf(' ', i);
                if (end < 0) end = n;
                value = options.substring(i, end);
                i = end;
            }
            if (!key.isEmpty()) out.put(key, value);
        }
        return out;
    }

    private static String opt(String options, String key, String fallback) {
        String v = parse(options).get(key);
        return v == null ? fallback : v;
    }

    private static long id(String options, String key) {
        String v = opt(options, key, "").trim();
        try {
            long n = Long.parseLong(v.endsWith(".0") ? v.substring(0, v.length() - 2) : v);
            if (n <= 0) throw new NumberFormatException();
            return n;
        } catch (NumberFormatException e) {
            throw new IllegalArgumentException(TITLE + ": " + key + " '" + v + "' is not a positive integer");
        }
    }

    private static long optionalId(String options) {
        return opt(options, "id", "").trim().isEmpty() ? 0 : id(options, "id");
    }

    private static double num(String options, String key) {
        String v = opt(options, key, "").trim();
        try {
            double d = Double.parseDouble(v);
            if (Double.isNaN(d) || Double.isInfinite(d)) throw new NumberFormatException();
            return d;
        } catch (NumberFormatException e) {
            throw new IllegalArgumentException(TITLE + ": " + key + " '" + v + "' is not a finite number (um)");
        }
    }

    private static final class GraphicsLess {
        static boolean headless() {
            return java.awt.GraphicsEnvironment.isHeadless();
        }
    }
}
