package org.tomodem.core;

import static org.junit.jupiter.api.Assertions.assertArrayEquals;
import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertThrows;
import static org.junit.jupiter.api.Assertions.assertTrue;

import ij.ImagePlus;
import ij.ImageStack;
import ij.io.FileSaver;
import ij.measure.Calibration;

import java.io.File;
import java.io.IOException;
import java.nio.charset.StandardCharsets;
import java.nio.file.Files;
import java.nio.file.Path;
import java.util.Arrays;

import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;

/**
 * The native TIFF reader seen from Java, on stacks that ImageJ itself writes (8-bit, unsigned
 * 16-bit, 32-bit float, calibrated and not), and on broken files: each gives one exception whose
 * message names the file, and the library carries on.
 */
class TiffStackReaderTest {
    static final int NX = 7, NY = 5, NZ = 4;

    @TempDir
    Path dir;

    /** Voxel value of (i, j, k) in the test stacks; distinct per voxel. */
    static int value(int i, int j, int k) {
        return i + NX * j + NX * NY * k;
    }

    /** The 8-bit test value: spans 0..255 and wraps. */
    static int u8(int i, int j, int k) {
        return (value(i, j, k) * 7) & 0xff;
    }

    /** Writes an NX x NY x NZ stack of the given bit depth with ImageJ's own TIFF writer. */
    static Path writeWithImageJ(Path dir, String name, int bitDepth, double sx, double sy, double sz,
            boolean calibrated) {
        ImageStack stack = new ImageStack(NX, NY);
        for (int k = 0; k < NZ; k++) {
            Object pixels;
            if (bitDepth == 8) {
                byte[] p = new byte[NX * NY];
                for (int j = 0; j < NY; j++) for (int i = 0; i < NX; i++) p[i + NX * j] = (byte) u8(i, j, k);
                pixels = p;
            } else if (bitDepth == 16) {
                short[] p = new short[NX * NY];
                for (int j = 0; j < NY; j++) for (int i = 0; i < NX; i++) p[i + NX * j] = (short) (40000 + value(i, j, k));
                pixels = p;
            } else {
                float[] p = new float[NX * NY];
                for (int j = 0; j < NY; j++) for (int i = 0; i < NX; i++) p[i + NX * j] = -1.25f * value(i, j, k) + 0.5f;
                pixels = p;
            }
            stack.addSlice("z" + k, pixels);
        }
        ImagePlus imp = new ImagePlus(name, stack);
        if (calibrated) {
            Calibration cal = imp.getCalibration();
            cal.pixelWidth = sx;
            cal.pixelHeight = sy;
            cal.pixelDepth = sz;
            cal.setUnit("micron");
        }
        Path path = dir.resolve(name);
        assertTrue(new FileSaver(imp).saveAsTiffStack(path.toString()), "ImageJ could not write " + path);
        return path;
    }

    @Test
    void readsInfoOfAnImageJ8BitStack() {
        Path p = writeWithImageJ(dir, "u8.tif", 8, 0.5, 0.75, 2.0, true);
        TiffInfo info = TomoDEM.readTiffInfo(p.toString());
        assertEquals(NX, info.width());
        assertEquals(NY, info.height());
        assertEquals(NZ, info.depth());
        assertEquals(8, info.bitDepth());
        assertTrue(info.calibrated());
        // ImageJ stores x/y as a rational resolution (1/0.75 -> 1333333/1000000) and reads back
        // 0.75000019 itself, so x and y agree with ImageJ to about 1e-6 relative (checked to 1e-5); z is exact text.
        assertEquals(0.5, info.spacingX(), 0.5e-5);
        assertEquals(0.75, info.spacingY(), 0.75e-5);
        assertEquals(2.0, info.spacingZ(), 1e-12);
        ImagePlus byImageJ = new ij.io.Opener().openImage(p.toString());
        assertEquals(byImageJ.getCalibration().pixelWidth, info.spacingX(), 1e-12);
        assertEquals(byImageJ.getCalibration().pixelHeight, info.spacingY(), 1e-12);
        assertEquals(p.toString(), info.path());
    }

    @Test
    void readsEverySliceOfEachTypeExactly() {
        for (int bits : new int[] {8, 16, 32}) {
            Path p = writeWithImageJ(dir, "s" + bits + ".tif", bits, 1.5, 1.5, 1.5, true);
            try (TiffStackReader r = TiffStackReader.open(p.toString())) {
                assertEquals(bits, r.info().bitDepth());
                for (int k = 0; k < NZ; k++) {
                    Object got = r.readSlice(k);
                    for (int j = 0; j < NY; j++) {
                        for (int i = 0; i < NX; i++) {
                            int at = i + NX * j;
                            String where = bits + "-bit voxel (" + i + "," + j + "," + k + ")";
                            if (bits == 8) assertEquals(u8(i, j, k), ((byte[]) got)[at] & 0xff, where);
                            else if (bits == 16) assertEquals(40000 + value(i, j, k), ((short[]) got)[at] & 0xffff, where);
                            else assertEquals(-1.25f * value(i, j, k) + 0.5f, ((float[]) got)[at], 0.0f, where);
                        }
                    }
                }
            }
        }
    }

    @Test
    void uncalibratedStackSaysSo() {
        Path p = writeWithImageJ(dir, "plain.tif", 8, 1, 1, 1, false);
        TiffInfo info = TomoDEM.readTiffInfo(p.toString());
        assertFalse(info.calibrated());
        assertEquals(NZ, info.depth());
    }

    @Test
    void truncatedStackGivesOneErrorNamingTheFileAndTheLibraryCarriesOn() throws IOException {
        // 64 x 64 x 8 16-bit: the pixel data (64 KiB) dominate the file, so cutting it in half
        // cuts into the data, not only into the page headers ImageJ writes after them.
        ImageStack st = new ImageStack(64, 64);
        for (int k = 0; k < 8; k++) st.addSlice("", new short[64 * 64]);
        Path good = dir.resolve("whole.tif");
        assertTrue(new FileSaver(new ImagePlus("whole", st)).saveAsTiffStack(good.toString()));
        byte[] bytes = Files.readAllBytes(good);
        Path cut = dir.resolve("cut.tif");
        Files.write(cut, Arrays.copyOf(bytes, bytes.length / 2));
        RuntimeException e = assertThrows(RuntimeException.class, () -> {
            try (TiffStackReader r = TiffStackReader.open(cut.toString())) {
                for (int k = 0; k < r.info().depth(); k++) r.readSlice(k);
            }
        });
        assertTrue(e instanceof IllegalArgumentException || e instanceof NativeException, e.toString());
        assertTrue(e.getMessage().contains("cut.tif"), e.getMessage());
        assertFalse(e.getMessage().contains("\n"), "one line: " + e.getMessage());
        // The good file still reads after the failure.
        assertEquals(8, TomoDEM.readTiffInfo(good.toString()).depth());
    }

    @Test
    void notATiffGivesAnErrorNamingTheFile() throws IOException {
        Path p = dir.resolve("notes.tif");
        Files.write(p, "this is not a TIFF file\n".getBytes(StandardCharsets.US_ASCII));
        RuntimeException e = assertThrows(RuntimeException.class, () -> TomoDEM.readTiffInfo(p.toString()));
        assertTrue(e instanceof IllegalArgumentException || e instanceof NativeException, e.toString());
        assertTrue(e.getMessage().contains("notes.tif"), e.getMessage());
        assertEquals(TomoDEM.version(), TomoDEM.version());
    }

    @Test
    void missingFileIsRefusedInJava() {
        String missing = dir.resolve("nothing-here.tif").toString();
        IllegalArgumentException e = assertThrows(IllegalArgumentException.class, () -> TomoDEM.readTiffInfo(missing));
        assertEquals("path: no such file: " + missing, e.getMessage());
        assertThrows(IllegalArgumentException.class, () -> TomoDEM.readTiffInfo(""));
        assertThrows(IllegalArgumentException.class, () -> TomoDEM.readTiffInfo(null));
    }

    @Test
    void readerChecksSliceIndexArrayTypeAndClosing() {
        Path p = writeWithImageJ(dir, "chk.tif", 8, 1, 1, 1, true);
        TiffStackReader r = TiffStackReader.open(p.toString());
        assertThrows(IllegalArgumentException.class, () -> r.readSlice(-1));
        assertThrows(IllegalArgumentException.class, () -> r.readSlice(NZ));
        assertThrows(IllegalArgumentException.class, () -> r.readSlice(0, new short[NX * NY]));
        assertThrows(IllegalArgumentException.class, () -> r.readSlice(0, new byte[NX * NY - 1]));
        assertThrows(IllegalArgumentException.class, () -> r.readSlice(0, "pixels"));
        byte[] s = new byte[NX * NY];
        r.readSlice(NZ - 1, s);
        assertEquals(u8(NX - 1, NY - 1, NZ - 1), s[NX * NY - 1] & 0xff);
        r.close();
        r.close();
        assertFalse(r.isOpen());
        assertThrows(IllegalStateException.class, () -> r.readSlice(0));
    }

    @Test
    void readsAFolderOfSingleSliceTiffs() throws IOException {
        Path folder = Files.createDirectory(dir.resolve("slices"));
        Path stackFile = writeWithImageJ(dir, "src.tif", 8, 1, 1, 1, true);
        ImagePlus imp = new ij.io.Opener().openImage(stackFile.toString());
        for (int k = 0; k < NZ; k++) {
            ImagePlus one = new ImagePlus("z", imp.getStack().getProcessor(k + 1));
            assertTrue(new FileSaver(one).saveAsTiff(folder.resolve(String.format("slice_%03d.tif", k)).toString()));
        }
        try (TiffStackReader r = TiffStackReader.open(folder.toString())) {
            assertEquals(NZ, r.info().depth());
            for (int k = 0; k < NZ; k++) {
                assertArrayEquals((byte[]) imp.getStack().getPixels(k + 1), (byte[]) r.readSlice(k), "slice " + k);
            }
        }
        assertTrue(new File(folder.toString()).isDirectory());
    }
}
