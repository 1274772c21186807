package org.tomodem.ij.edit;

import ij.IJ;
import ij.ImageJ;
import ij.ImageListener;
import ij.ImagePlus;
import ij.WindowManager;
import ij.gui.ImageCanvas;
import ij.gui.ImageWindow;
import ij.gui.Overlay;
import ij.text.TextPanel;
import ij.text.TextWindow;

import java.awt.Frame;
import java.awt.Rectangle;
import java.awt.event.KeyEvent;
import java.awt.event.KeyListener;
import java.awt.event.MouseAdapter;
import java.awt.event.MouseEvent;
import java.awt.event.MouseListener;
import java.awt.event.MouseMotionListener;
import java.io.IOException;
import java.util.ArrayList;
import java.util.List;

import org.tomodem.core.Bead;
import org.tomodem.ij.Results;

/**
 * The interactive bead editor on an image window: the overlay of {@link BeadOverlay} over the
 * tomograph, mouse and keys on its canvas, and the side table "Beads" kept in sync, all views
 * of one {@link BeadEditor}. Every edit made here is recorded as an Edit Beads macro call, so
 * a recorded session replays in batch.
 *
 * <p>Mouse: click selects (ctrl-click adds to the selection, for merge); drag moves the bead in
 * the slice plane; shift-drag resizes it; with add mode on (key a), click a centre and drag
 * the radius. Keys: n / p next / previous flagged bead (jumps to its slice and centres it),
 * Delete or Backspace deletes, m merges the two selected, s splits into 2 (shift-s asks k),
 * r re-fits the selected bead to the gray tomograph (Esc cancels a running split or re-fit),
 * f flags / unflags, arrows move by one voxel in x, y and , . in z, [ ] shrink / grow by half
 * a voxel, i shows ids, z undo, y redo, ctrl-s save, Esc clears the selection. Other keys go
 * to ImageJ (so + and - still zoom, &lt; and &gt; change slices).
 */
public final class EditorView implements BeadEditor.Listener, KeyListener, MouseListener, MouseMotionListener,
        ImageListener {
    /** Where the view sends macro calls and errors (the plugin layer). */
    public interface Host {
        void record(BeadEditor editor, String options);

        void error(Throwable t);

        BeadSplitter splitter();

        BeadRefitter refitter();
    }

    private final ImagePlus imp;
    private final BeadEditor editor;
    private final Host host;
    private final BeadOverlay.Cylinder container;
    private ImageCanvas canvas;
    private ImageWindow window;
    private boolean ids;
    private boolean addMode;
    private boolean attached;
    // Mouse drag state (pixel coordinates of the press; um of the bead then).
    private Bead dragged;
    private double pressX, pressY;
    private boolean resizing, adding, dragMoved;
    private Bead preview;
    private TextPanel hookedTable;

    public EditorView(ImagePlus imp, BeadEditor editor, BeadOverlay.Cylinder container, Host host) {
        this.imp = imp;
        this.editor = editor;
        this.container = container;
        this.host = host;
    }

    public ImagePlus image() {
        return imp;
    }

    public BeadEditor editor() {
        return editor;
    }

    /** Takes over the canvas's mouse and keys (ImageJ's own handlers get what the editor does not use). */
    public void attach() {
        window = imp.getWindow();
        if (window == null) throw new IllegalStateException("Edit Beads: " + imp.getTitle() + " has no window");
        canvas = window.getCanvas();
        ImageJ ij = IJ.getInstance();
        canvas.removeMouseListener(canvas);
        canvas.removeMouseMotionListener(canvas);
        if (ij != null) {
            canvas.removeKeyListener(ij);
            window.removeKeyListener(ij);
        }
        canvas.addMouseListener(this);
        canvas.addMouseMotionListener(this);
        canvas.addKeyListener(this);
        window.addKeyListener(this);
        ImagePlus.addImageListener(this);
        editor.addListener(this);
        attached = true;
        refresh();
        showTable();
        IJ.showStatus("Edit Beads: " + editor.size() + " beads, " + editor.flaggedCount()
                + " flagged; n = next flagged, a = add, z = undo, ctrl-s = save");
    }

    /** Gives the canvas back to ImageJ. */
    public void detach() {
        if (!attached) return;
        attached = false;
        editor.removeListener(this);
        ImagePlus.removeImageListener(this);
        canvas.removeMouseListener(this);
        canvas.removeMouseMotionListener(this);
        canvas.removeKeyListener(this);
        window.removeKeyListener(this);
        canvas.addMouseListener(canvas);
        canvas.addMouseMotionListener(canvas);
        ImageJ ij = IJ.getInstance();
        if (ij != null) {
            canvas.addKeyListener(ij);
            window.addKeyListener(ij);
        }
    }

    public boolean isAttached() {
        return attached;
    }

    // ---- model -> views -----------------------------------------------------------------

    @Override
    public void changed(BeadEditor e) {
        refresh();
        showTable();
    }

    void refresh() {
        List<Bead> beads = editor.beads();
        if (preview != null) {
            beads = new ArrayList<Bead>(beads);
            boolean replaced = false;
            for (int i = 0; i < beads.size(); i++) {
                if (beads.get(i).id == preview.id) {
                    beads.set(i, preview);
                    replaced = true;
                }
            }
            if (!replaced) beads.add(preview);
        }
        Overlay o = BeadOverlay.build(imp, beads, editor.selection(), container, ids);
        imp.setOverlay(o);
    }

    private void showTable() {
        Results.show(Results.beadTable(editor.list()), Results.BEADS);
        Frame f = WindowManager.getFrame(Results.BEADS);
        if (!(f instanceof TextWindow)) return;
        TextPanel tp = ((TextWindow) f).getTextPanel();
        if (hookedTable != tp) {
            hookedTable = tp;
            tp.addMouseListener(new MouseAdapter() {
                @Override
                public void mouseReleased(MouseEvent e) {
                    int row = tp.getSelectionStart();
                    if (attached && row >= 0 && row < editor.size()) {
                        Bead b = editor.beads().get(row);
                        editor.select(b.id);
                        centreOn(b);
                    }
                }
            });
        }
        Bead sel = editor.selected();
        if (sel != null) {
            int row = editor.beads().indexOf(sel);
            if (row >= 0) tp.setSelection(row, row);
        }
    }

    /** Shows the slice through the bead's centre and centres the view on it. */
    void centreOn(Bead b) {
        double[] s = BeadOverlay.voxelUm(imp);
        int slice = (int) Math.max(1, Math.min(imp.getStackSize(), Math.floor(b.z / s[2] - 0.5 + 0.5) + 1));
        imp.setSlice(slice);
        if (canvas != null) {
            Rectangle r = canvas.getSrcRect();
            int cx = (int) Math.round(b.x / s[0]), cy = (int) Math.round(b.y / s[1]);
            int x = Math.max(0, Math.min(imp.getWidth() - r.width, cx - r.width / 2));
            int y = Math.max(0, Math.min(imp.getHeight() - r.height, cy - r.height / 2));
            canvas.setSourceRect(new Rectangle(x, y, r.width, r.height));
            canvas.repaint();
        }
        IJ.showStatus("bead " + b.id + " (" + b.status + (b.flagReason().isEmpty() ? "" : ", " + b.flagReason())
                + "), slice " + slice + "; " + editor.flaggedCount() + " flagged");
    }

    // ---- actions (each recorded) --------------------------------------------------------

    private interface Action {
        BeadEditor.Edit run() throws IOException;
    }

    private void edit(Action a) {
        try {
            BeadEditor.Edit e = a.run();
            if (e != null) host.record(editor, e.macroOptions());
        } catch (IOException | RuntimeException ex) {
            report(ex);
        }
    }

    /** The split or re-fit running now, or null. */
    private volatile Thread background;

    /**
     * A split or re-fit re-runs native work: off the event thread (and outside the editor's
     * lock), so the window repaints and Esc reaches its progress listener. One at a time.
     */
    private void editInBackground(final String what, final Action a) {
        if (background != null && background.isAlive()) {
            IJ.showStatus("Edit Beads: a " + what + " waits for the one running (Esc cancels it)");
            return;
        }
        Thread t = new Thread(new Runnable() {
            @Override
            public void run() {
                try {
                    edit(a);
                } finally {
                    background = null;
                }
            }
        }, "TomoDEM Edit Beads " + what);
        background = t;
        t.start();
    }

    /** True while a split or re-fit runs. */
    public boolean busy() {
        Thread t = background;
        return t != null && t.isAlive();
    }

    // An error dialog shown from inside a key or mouse handler can miss the keyboard focus
    // (the event being dispatched still holds it), so it is shown from a thread of its own,
    // as ImageJ shows a command's errors.
    private void report(final Throwable t) {
        Thread th = new Thread(new Runnable() {
            @Override
            public void run() {
                host.error(t);
            }
        }, "TomoDEM Edit Beads error");
        th.start();
    }

    private void control(String action) {
        try {
            boolean done;
            if (action.equals("undo")) done = editor.undo();
            else if (action.equals("redo")) done = editor.redo();
            else {
                editor.save();
                done = true;
                IJ.showStatus("Edit Beads: saved " + editor.source());
            }
            if (done) host.record(editor, "action=" + action);
            else IJ.showStatus("Edit Beads: nothing to " + action);
        } catch (IOException | RuntimeException ex) {
            report(ex);
        }
    }

    // ---- mouse --------------------------------------------------------------------------

    private double[] um(MouseEvent e) {
        double[] s = BeadOverlay.voxelUm(imp);
        double px = canvas.offScreenXD(e.getX()), py = canvas.offScreenYD(e.getY());
        return new double[] {px * s[0], py * s[1], (imp.getCurrentSlice() - 0.5) * s[2]};
    }

    @Override
    public void mousePressed(MouseEvent e) {
        canvas.requestFocus();
        double[] p = um(e);
        pressX = p[0];
        pressY = p[1];
        dragMoved = false;
        preview = null;
        if (addMode) {
            adding = true;
            return;
        }
        Bead b = editor.beadAt(p[0], p[1], p[2]);
        if (b == null) {
            editor.select(0);
            dragged = null;
            return;
        }
        if (e.isControlDown() || e.isMetaDown()) editor.toggleSelection(b.id);
        else editor.select(b.id);
        dragged = b;
        resizing = e.isShiftDown();
    }

    @Override
    public void mouseDragged(MouseEvent e) {
        double[] p = um(e);
        double[] s = BeadOverlay.voxelUm(imp);
        if (Math.hypot((p[0] - pressX) / s[0], (p[1] - pressY) / s[1]) < 1) return;
        dragMoved = true;
        if (adding) {
            double r = Math.max(s[0], Math.hypot(p[0] - pressX, p[1] - pressY));
            preview = new Bead(Long.MAX_VALUE, pressX, pressY, p[2], r, Bead.MANUAL);
        } else if (dragged != null) {
            preview = resizing ? dragged.withRadius(radiusThrough(dragged, p), Bead.MANUAL)
                    : dragged.withCentre(dragged.x + p[0] - pressX, dragged.y + p[1] - pressY, dragged.z, Bead.MANUAL);
        }
        refresh();
    }

    private static double radiusThrough(Bead b, double[] p) {
        double dx = p[0] - b.x, dy = p[1] - b.y, dz = p[2] - b.z;
        return Math.max(1e-3, Math.sqrt(dx * dx + dy * dy + dz * dz));
    }

    @Override
    public void mouseReleased(MouseEvent e) {
        final Bead pv = preview;
        preview = null;
        if (adding) {
            adding = false;
            if (dragMoved && pv != null) {
                addMode = false;
                edit(() -> editor.add(0, pv.x, pv.y, pv.z, pv.r));
            } else {
                refresh();
            }
            return;
        }
        if (dragMoved && dragged != null && pv != null) {
            final Bead d = dragged;
            if (resizing) edit(() -> editor.resize(d.id, pv.r));
            else edit(() -> editor.move(d.id, pv.x, pv.y, pv.z));
        } else if (dragMoved) {
            refresh();
        }
        dragged = null;
    }

    @Override
    public void mouseClicked(MouseEvent e) {}

    @Override
    public void mouseEntered(MouseEvent e) {}

    @Override
    public void mouseExited(MouseEvent e) {}

    @Override
    public void mouseMoved(MouseEvent e) {
        double[] p = um(e);
        Bead b = editor.beadAt(p[0], p[1], p[2]);
        if (b != null) IJ.showStatus("bead " + b.id + " r " + IJ.d2s(b.r, 1) + " um, " + b.status);
        else imp.mouseMoved(canvas.offScreenX(e.getX()), canvas.offScreenY(e.getY()));
    }

    // ---- keys ---------------------------------------------------------------------------

    @Override
    public void keyPressed(KeyEvent e) {
        if (!handle(e)) {
            ImageJ ij = IJ.getInstance();
            if (ij != null) ij.keyPressed(e);
        } else {
            e.consume();
        }
    }

    private boolean handle(KeyEvent e) {
        int code = e.getKeyCode();
        char ch = Character.toLowerCase(e.getKeyChar());
        boolean ctrl = e.isControlDown() || e.isMetaDown();
        final Bead sel = editor.selected();
        double[] s = BeadOverlay.voxelUm(imp);
        if (ctrl && code == KeyEvent.VK_S) {
            control("save");
            return true;
        }
        if (ctrl) return false;
        if (code == KeyEvent.VK_DELETE || code == KeyEvent.VK_BACK_SPACE) {
            if (sel != null) edit(() -> editor.delete(sel.id));
            return true;
        }
        if (code == KeyEvent.VK_ESCAPE) {
            // The editor holds the keys ImageJ would see: pass Esc on to the running native
            // work's progress listener (ImageJProgress reads IJ.escapePressed()).
            if (busy()) {
                IJ.setKeyDown(KeyEvent.VK_ESCAPE);
                IJ.showStatus("Edit Beads: cancelling");
                return true;
            }
            addMode = false;
            editor.select(0);
            return true;
        }
        if (sel != null) {
            double dx = 0, dy = 0, dz = 0;
            if (code == KeyEvent.VK_LEFT) dx = -s[0];
            else if (code == KeyEvent.VK_RIGHT) dx = s[0];
            else if (code == KeyEvent.VK_UP) dy = -s[1];
            else if (code == KeyEvent.VK_DOWN) dy = s[1];
            else if (ch == ',') dz = -s[2];
            else if (ch == '.') dz = s[2];
            if (dx != 0 || dy != 0 || dz != 0) {
                final double nx = sel.x + dx, ny = sel.y + dy, nz = sel.z + dz;
                edit(() -> editor.move(sel.id, nx, ny, nz));
                return true;
            }
            if (ch == '[' || ch == ']') {
                final double nr = Math.max(0.5 * s[0], sel.r + (ch == ']' ? 0.5 : -0.5) * s[0]);
                edit(() -> editor.resize(sel.id, nr));
                return true;
            }
        }
        switch (ch) {
            case 'n':
            case 'p': {
                Bead b = ch == 'n' ? editor.nextFlagged() : editor.previousFlagged();
                if (b == null) IJ.showStatus("Edit Beads: no flagged bead left");
                else centreOn(b);
                return true;
            }
            case 'm': {
                final List<Long> two = editor.selection();
                if (two.size() != 2) {
                    IJ.showStatus("Edit Beads: merge needs two selected beads (ctrl-click the second)");
                } else {
                    edit(() -> editor.merge(two.get(0), two.get(1)));
                }
                return true;
            }
            case 's': {
                if (sel == null) return true;
                int k = 2;
                if (e.isShiftDown()) {
                    double v = IJ.getNumber("Split bead " + sel.id + " into", 2);
                    if (v == IJ.CANCELED || v < 2) return true;
                    k = (int) v;
                }
                final int parts = k;
                editInBackground("split", () -> editor.split(sel.id, parts, host.splitter()));
                return true;
            }
            case 'r': {
                if (sel == null) return true;
                editInBackground("re-fit", () -> editor.refit(sel.id, host.refitter()));
                return true;
            }
            case 'f': {
                if (sel != null) {
                    final String st = sel.isFlagged() ? Bead.MANUAL : Bead.FLAGGED;
                    edit(() -> editor.setStatus(sel.id, st));
                }
                return true;
            }
            case 'a':
                addMode = !addMode;
                IJ.showStatus(addMode ? "Edit Beads: click a centre and drag the radius" : "Edit Beads: add mode off");
                return true;
            case 'i':
                ids = !ids;
                refresh();
                return true;
            case 'z':
                control("undo");
                return true;
            case 'y':
                control("redo");
                return true;
            default:
                return false;
        }
    }

    @Override
    public void keyReleased(KeyEvent e) {
        ImageJ ij = IJ.getInstance();
        if (ij != null) ij.keyReleased(e);
    }

    @Override
    public void keyTyped(KeyEvent e) {}

    // ---- image life ---------------------------------------------------------------------

    @Override
    public void imageOpened(ImagePlus i) {}

    @Override
    public void imageUpdated(ImagePlus i) {}

    @Override
    public void imageClosed(ImagePlus i) {
        if (i != imp) return;
        detach();
        if (editor.unsavedEdits() > 0 && !ij.macro.Interpreter.isBatchMode()
                && IJ.showMessageWithCancel("Edit Beads", "Save the " + editor.unsavedEdits() + " unsaved edits to\n"
                        + editor.source() + "?\n(Cancel keeps them in the journal " + editor.journalPath() + ")")) {
            control("save");
        }
    }
}
