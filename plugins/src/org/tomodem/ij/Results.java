package org.tomodem.ij;

import ij.ImagePlus;
import ij.WindowManager;
import ij.gui.Plot;
import ij.measure.ResultsTable;

import java.awt.Color;
import java.io.IOException;
import java.nio.charset.StandardCharsets;
import java.nio.file.Files;
import java.nio.file.Path;
import java.util.List;
import java.util.Map;

import org.tomodem.core.Bead;
import org.tomodem.core.BeadList;
import org.tomodem.core.CsvTable;
import org.tomodem.core.Json;
import org.tomodem.core.ProgressListener;

/**
 * How commands show what a step wrote: bead lists as the ResultsTable titled "Beads" (columns
 * of the contract's CSV), other CSVs and JSON summaries as named tables, stage images as
 * calibrated stacks, curves as ImageJ Plot windows. Everything shown is read from the files
 * the native command wrote; nothing is computed here.
 */
public final class Results {
    public static final String BEADS = "Beads";

    private Results() {}

    /** The bead list as a table: the contract's columns, then every extra column the list has. */
    public static ResultsTable beadTable(BeadList list) {
        ResultsTable rt = new ResultsTable();
        rt.showRowNumbers(false);
        for (Bead b : list.beads()) {
            rt.incrementCounter();
            rt.addValue("id", b.id);
            rt.addValue("x_um", b.x);
            rt.addValue("y_um", b.y);
            rt.addValue("z_um", b.z);
            rt.addValue("r_um", b.r);
            rt.addValue("status", b.status);
            for (String c : list.extraColumns()) {
                String v = b.column(c);
                double n = CsvTable.toNumber(v);
                if (!Double.isNaN(n) || v.isEmpty()) rt.addValue(c, v.isEmpty() ? Double.NaN : n);
                else rt.addValue(c, v);
            }
        }
        for (String c : new String[] {"x_um", "y_um", "z_um", "r_um"}) {
            int col = rt.getColumnIndex(c);
            if (col >= 0) rt.setDecimalPlaces(col, 4);
        }
        return rt;
    }

    /** Reads the bead CSV and shows it as the table "Beads"; returns the list. */
    static BeadList showBeads(String csv) throws IOException {
        BeadList list = BeadList.read(java.nio.file.Paths.get(csv));
        show(beadTable(list), BEADS);
        return list;
    }

    /**
     * Shows the table in the text window with this title, on the event thread. ResultsTable.show
     * clears the window's lines and appends the new ones from the calling thread; a repaint that
     * falls between reads a line already gone (ImageJ's TextCanvas.getChars throws
     * ArrayIndexOutOfBounds on the event thread). A command runs on its own thread, so the
     * update is handed to the event thread and waited for.
     */
    public static void show(final ResultsTable rt, final String title) {
        if (java.awt.GraphicsEnvironment.isHeadless() || java.awt.EventQueue.isDispatchThread()) {
            rt.show(title);
            return;
        }
        try {
            java.awt.EventQueue.invokeAndWait(new Runnable() {
                @Override
                public void run() {
                    rt.show(title);
                }
            });
        } catch (InterruptedException e) {
            Thread.currentThread().interrupt();
        } catch (java.lang.reflect.InvocationTargetException e) {
            Throwable cause = e.getCause();
            if (cause instanceof RuntimeException) throw (RuntimeException) cause;
            if (cause instanceof Error) throw (Error) cause;
            throw new IllegalStateException("showing the table " + title + ": " + cause, cause);
        }
    }

    /** A CSV file as a table with this title. */
    static ResultsTable showCsv(Path csv, String title) throws IOException {
        CsvTable t = CsvTable.read(csv);
        ResultsTable rt = new ResultsTable();
        rt.showRowNumbers(false);
        for (int i = 0; i < t.rows(); i++) rt.incrementCounter();
        for (String c : t.header()) {
            String[] v = t.texts(c);
            for (int i = 0; i < v.length; i++) {
                double n = CsvTable.toNumber(v[i]);
                if (Double.isNaN(n) && !v[i].isEmpty() && !v[i].equalsIgnoreCase("nan")) rt.setValue(c, i, v[i]);
                else rt.setValue(c, i, n);
            }
        }
        show(rt, title);
        return rt;
    }

    /** The scalar keys of a JSON object file as a one-row table with this title; returns the object. */
    static Map<String, Object> showJson(Path json, String title) throws IOException {
        Map<String, Object> o = Json.object(new String(Files.readAllBytes(json), StandardCharsets.UTF_8), json.toString());
        ResultsTable rt = new ResultsTable();
        rt.showRowNumbers(false);
        rt.incrementCounter();
        for (Map.Entry<String, Object> e : o.entrySet()) {
            Object v = e.getValue();
            if (v instanceof Double) rt.addValue(e.getKey(), (Double) v);
            else if (v instanceof Boolean) rt.addValue(e.getKey(), ((Boolean) v) ? 1 : 0);
            else if (v instanceof String) rt.addValue(e.getKey(), (String) v);
        }
        show(rt, title);
        return o;
    }

    /** Opens a stage image the command wrote, calibrated, and shows it. */
    static ImagePlus openStack(String path, ProgressListener progress) {
        ImagePlus imp = OpenTomograph.open(path, "auto", progress);
        imp.show();
        // In batch mode show() does not always make it the macro's current image (a Plot
        // shown before keeps that place); a macro expects the stack it just opened.
        if (ij.macro.Interpreter.isBatchMode()) WindowManager.setTempCurrentImage(imp);
        return imp;
    }

    /** The open image read from this file, or null. */
    static ImagePlus openImageOf(String path) {
        if (path == null || path.isEmpty()) return null;
        String name = new java.io.File(path).getName();
        int[] ids = WindowManager.getIDList();
        if (ids == null) return null;
        for (int id : ids) {
            ImagePlus imp = WindowManager.getImage(id);
            if (imp != null && name.equals(imp.getTitle())) return imp;
        }
        return null;
    }

    private static final Color[] COLOURS = {Color.BLUE, Color.RED, new Color(0, 140, 0), Color.MAGENTA, Color.ORANGE};

    /** A plot of columns of a CSV against one of them. */
    static Plot plotColumns(String title, CsvTable t, String x, List<String> ys, String yLabel) {
        Plot p = new Plot(title, x, yLabel);
        double[] xs = t.numbers(x);
        int i = 0;
        StringBuilder legend = new StringBuilder();
        for (String y : ys) {
            if (!t.has(y)) continue;
            p.setColor(COLOURS[i++ % COLOURS.length]);
            p.add("line", xs, t.numbers(y));
            legend.append(legend.length() == 0 ? "" : "\t").append(y);
        }
        p.setColor(Color.BLACK);
        if (i > 1) p.addLegend(legend.toString());
        p.setLimitsToFit(false);
        return p;
    }
}
