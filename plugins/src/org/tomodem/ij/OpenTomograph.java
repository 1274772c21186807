package org.tomodem.ij;

import ij.IJ;
import ij.ImagePlus;
import ij.ImageStack;
import ij.Macro;
import ij.gui.GenericDialog;
import ij.io.OpenDialog;
import ij.measure.Calibration;
import ij.plugin.PlugIn;

import java.io.File;

import org.tomodem.core.CancelledException;
import org.tomodem.core.ProgressListener;
import org.tomodem.core.TiffInfo;
import org.tomodem.core.TiffStackReader;
import org.tomodem.core.TomoDEM;

/**
 * Plugins&gt;TomoDEM&gt;Open Tomograph...: opens a TIFF stack through the native reader, with the
 * calibration the core sees (voxel size in micrometres), so ImageJ and the CLI agree on every
 * coordinate. The file is checked first: a corrupt, truncated or unsupported file gives one
 * error naming the file and the reason, and ImageJ carries on. A stack larger than half the
 * free memory opens as a virtual stack (load=auto), or as asked (load=memory / load=virtual).
 *
 * <pre>
 *   run("Open Tomograph...", "path=/data/scan.tif load=auto");
 * </pre>
 */
public class OpenTomograph implements PlugIn {
    public static final String TITLE = "Open Tomograph";
    static final String[] LOAD = {"auto", "memory", "virtual"};

    private static String lastPath = "";

    @Override
    public void run(String arg) {
        String path = lastPath;
        if (Macro.getOptions() == null) {
            OpenDialog od = new OpenDialog("Open Tomograph", arg == null || arg.isEmpty() ? null : arg);
            if (od.getFileName() == null) return;
            path = od.getPath();
        }
        GenericDialog gd = new GenericDialog(TITLE);
        gd.addFileField("path", path, 40);
        gd.addChoice("load", LOAD, LOAD[0]);
        gd.addMessage("auto: a virtual stack when the file is over half the free memory");
        gd.showDialog();
        if (gd.wasCanceled()) return;
        path = gd.getNextString().trim();
        String load = gd.getNextChoice();
        ImageJProgress progress = new ImageJProgress(TITLE);
        try {
            ImagePlus imp = open(path, load, progress);
            lastPath = path;
            progress.done();
            imp.show();
        } catch (RuntimeException | UnsatisfiedLinkError | OutOfMemoryError e) {
            if (!CommandErrors.isReportable(e)) throw e;
            CommandErrors.report(TITLE, e);
        }
    }

    /**
     * Opens path as a calibrated image (not shown). load is "auto", "memory" or "virtual".
     *
     * @throws IllegalArgumentException bad arguments, or a file the core refuses
     * @throws org.tomodem.core.NativeException a file that cannot be read
     * @throws CancelledException progress returned false
     */
    public static ImagePlus open(String path, String load, ProgressListener progress) {
        if (path == null || path.isEmpty()) throw new IllegalArgumentException("path: no file given (path=...)");
        if (!java.util.Arrays.asList(LOAD).contains(load)) {
            throw new IllegalArgumentException("load: '" + load + "' is not auto, memory or virtual");
        }
        if (progress == null) progress = ProgressListener.NONE;
        TiffInfo info = TomoDEM.readTiffInfo(path);
        boolean virtual = load.equals("virtual")
                || (load.equals("auto") && info.bytes() > freeMemory() / 2);
        TiffStackReader reader = TiffStackReader.open(path);
        ImageStack stack;
        try {
            if (virtual) {
                // Reading the last slice now proves the file is complete, so a truncated stack
                // fails here with one message, not later on the slice someone scrolls to.
                reader.readSlice((int) info.depth() - 1);
                stack = new NativeVirtualStack(reader);
            } else {
                stack = readAll(reader, progress);
            }
        } catch (RuntimeException | Error e) {
            reader.close();
            throw e;
        }
        ImagePlus imp = new ImagePlus(new File(path).getName(), stack);
        if (stack instanceof NativeVirtualStack) ((NativeVirtualStack) stack).closeWith(imp);
        calibrate(imp, reader.info());
        if (!virtual) reader.close();
        imp.setProperty("Info", "TomoDEM tomograph: " + path + "\n" + info + "\n");
        return imp;
    }

    private static ImageStack readAll(TiffStackReader reader, ProgressListener progress) {
        TiffInfo info = reader.info();
        int n = (int) info.depth();
        ImageStack stack = new ImageStack((int) info.width(), (int) info.height());
        for (int k = 0; k < n; k++) {
            stack.addSlice("z" + k, reader.readSlice(k));
            if (!progress.progress((k + 1) / (double) n, "reading slice " + (k + 1) + "/" + n)) {
                throw new CancelledException("cancelled while reading " + info.path());
            }
        }
        return stack;
    }

    /** Voxel size in micrometres from the core; an uncalibrated file stays in pixels. */
    static void calibrate(ImagePlus imp, TiffInfo info) {
        Calibration cal = new Calibration(imp);
        if (info.calibrated()) {
            cal.pixelWidth = info.spacingX();
            cal.pixelHeight = info.spacingY();
            cal.pixelDepth = info.spacingZ();
            cal.setUnit("micron");
        }
        imp.setCalibration(cal);
    }

    private static long freeMemory() {
        return IJ.maxMemory() - IJ.currentMemory();
    }
}
