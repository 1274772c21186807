package org.tomodem.ij;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertThrows;
import static org.junit.jupiter.api.Assertions.assertTrue;

import ij.ImagePlus;
import ij.measure.Calibration;

import java.io.IOException;
import java.nio.file.Files;
import java.nio.file.Path;
import java.util.ArrayList;
import java.util.Arrays;
import java.util.List;

import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.tomodem.core.CancelledException;
import org.tomodem.core.NativeException;
import org.tomodem.core.TomoDEM;

/**
 * Open Tomograph without its dialog (the macro path): calibration from the native reader, in
 * memory and virtual, progress and cancel, and a broken file refused with one message.
 */
class OpenTomographTest {
    static final int NX = 6, NY = 4, NZ = 5;

    @TempDir
    Path dir;

    Path write16(String name, double s) {
        ij.ImageStack stack = new ij.ImageStack(NX, NY);
        for (int k = 0; k < NZ; k++) {
            short[] p = new short[NX * NY];
            for (int i = 0; i < p.length; i++) p[i] = (short) (1000 * k + i);
            stack.addSlice("", p);
        }
        ImagePlus imp = new ImagePlus(name, stack);
        Calibration cal = imp.getCalibration();
        cal.pixelWidth = s;
        cal.pixelHeight = s;
        cal.pixelDepth = 2 * s;
        cal.setUnit("micron");
        Path path = dir.resolve(name);
        assertTrue(new ij.io.FileSaver(imp).saveAsTiffStack(path.toString()));
        return path;
    }

    @Test
    void opensInMemoryWithTheNativeCalibrationAndReportsProgress() {
        Path p = write16("scan.tif", 12.5);
        final List<Double> seen = new ArrayList<>();
        ImagePlus imp = OpenTomograph.open(p.toString(), "memory", (f, stage) -> seen.add(f));
        assertEquals(NZ, imp.getStackSize());
        assertFalse(imp.getStack().isVirtual());
        assertEquals(16, imp.getBitDepth());
        Calibration cal = imp.getCalibration();
        // x/y go through ImageJ's rational TIFF resolution (about 1e-6 relative), z is exact.
        assertEquals(12.5, cal.pixelWidth, 12.5e-5);
        assertEquals(12.5, cal.pixelHeight, 12.5e-5);
        assertEquals(25.0, cal.pixelDepth, 1e-12);
        assertEquals("micron", cal.getUnit());
        assertEquals(3000 + 7, imp.getStack().getProcessor(4).get(7 % NX, 7 / NX));
        assertEquals(NZ, seen.size());
        assertEquals(1.0, seen.get(seen.size() - 1), 0.0);
    }

    @Test
    void opensVirtualAndClosesTheReaderWithTheImage() throws Exception {
        Path p = write16("big.tif", 3.0);
        ImagePlus imp = OpenTomograph.open(p.toString(), "virtual", null);
        assertTrue(imp.getStack() instanceof NativeVirtualStack);
        NativeVirtualStack vs = (NativeVirtualStack) imp.getStack();
        assertEquals(NZ, vs.getSize());
        assertEquals(1000 * 2 + 5, vs.getProcessor(3).get(5, 0));
        assertEquals(3.0, imp.getCalibration().pixelWidth, 3e-5);
        assertTrue(vs.reader().isOpen());
        // Closing an image window flushes the image, which tells the image listeners.
        // ImageJ tells its listeners on the event thread.
        imp.flush();
        java.awt.EventQueue.invokeAndWait(() -> { });
        assertFalse(vs.reader().isOpen());
    }

    @Test
    void escapeCancelsReading() {
        Path p = write16("cancel.tif", 1.0);
        CancelledException e = assertThrows(CancelledException.class,
                () -> OpenTomograph.open(p.toString(), "memory", (f, stage) -> f < 0.5));
        assertTrue(e.getMessage().contains("cancel.tif"), e.getMessage());
    }

    @Test
    void escapeInImageJCancelsThroughImageJProgress() {
        Path p = write16("esc.tif", 1.0);
        ImageJProgress progress = new ImageJProgress("Open Tomograph");
        assertTrue(progress.progress(0.1, "reading"));
        // What ImageJ's key handler does when Esc is pressed.
        ij.IJ.setKeyDown(java.awt.event.KeyEvent.VK_ESCAPE);
        assertFalse(progress.progress(0.2, "reading"));
        CancelledException e = assertThrows(CancelledException.class,
                () -> OpenTomograph.open(p.toString(), "memory", progress));
        assertTrue(e.getMessage().contains("esc.tif"), e.getMessage());
        // A new command run starts with Esc cleared.
        assertTrue(new ImageJProgress("Open Tomograph").progress(0.0, "reading"));
        assertEquals(NZ, OpenTomograph.open(p.toString(), "memory", new ImageJProgress("x")).getStackSize());
    }

    @Test
    void corruptFileIsRefusedWithOneLineNamingIt() throws IOException {
        Path good = write16("good.tif", 1.0);
        byte[] bytes = Files.readAllBytes(good);
        Path bad = dir.resolve("corrupt.tif");
        Files.write(bad, Arrays.copyOf(bytes, 200));
        RuntimeException e = assertThrows(RuntimeException.class,
                () -> OpenTomograph.open(bad.toString(), "auto", null));
        assertTrue(e instanceof IllegalArgumentException || e instanceof NativeException, e.toString());
        assertTrue(e.getMessage().contains("corrupt.tif"), e.getMessage());
        assertTrue(CommandErrors.isReportable(e));
        assertFalse(CommandErrors.message(e).contains("\n"));
        assertEquals(NZ, OpenTomograph.open(good.toString(), "auto", null).getStackSize());
        assertTrue(TomoDEM.version().length() > 0);
    }

    @Test
    void badLoadModeIsRefused() {
        Path p = write16("x.tif", 1.0);
        IllegalArgumentException e = assertThrows(IllegalArgumentException.class,
                () -> OpenTomograph.open(p.toString(), "lazy", null));
        assertEquals("load: 'lazy' is not auto, memory or virtual", e.getMessage());
    }
}
