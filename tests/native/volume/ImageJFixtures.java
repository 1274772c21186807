// Files that ImageJ itself writes, and what ImageJ itself reads, for the
// volume round-trip tests (imagej_interop_test.cpp). Run as a single-file
// source program in true headless mode, no screen needed:
//
//   java -Djava.awt.headless=true -cp /usr/share/java/ij.jar ImageJFixtures.java write OUTDIR
//   java -Djava.awt.headless=true -cp /usr/share/java/ij.jar ImageJFixtures.java read IN.tif OUT [IN2.tif OUT2 ...]
//   java -Djava.awt.headless=true -Xmx8g -cp /usr/share/java/ij.jar ImageJFixtures.java checksum IN.tif [...]
//
// "write" saves stacks with ij.io.FileSaver (ImageJ's own TIFF encoder, its
// default big-endian byte order unless noted). Voxel values follow the formulas
// of value_u8/value_u16/value_f32, which the C++ test computes identically.
// "read" opens each file with ij.IJ.openImage and writes OUT.txt (one line:
// nx ny nz bitDepth pixelWidth pixelHeight pixelDepth unit checksum) and
// OUT.raw (the voxels ImageJ read, little-endian, x fastest, then y, then
// slice). "checksum" prints that line for each file, without the dump (for
// stacks of several GB). checksum: 64-bit FNV-1a of the little-endian voxel
// bytes, in hex.
import ij.IJ;
import ij.ImagePlus;
import ij.ImageStack;
import ij.Prefs;
import ij.io.FileSaver;
import ij.measure.Calibration;
import ij.process.ByteProcessor;
import ij.process.FloatProcessor;
import ij.process.ImageProcessor;
import ij.process.ShortProcessor;

import java.io.BufferedOutputStream;
import java.io.File;
import java.io.FileOutputStream;
import java.io.IOException;
import java.io.OutputStream;
import java.io.PrintWriter;

public class ImageJFixtures {
    static int valueU8(int i, int j, int k) { return (i * 7 + j * 13 + k * 29) % 256; }
    static int valueU16(int i, int j, int k) { return (i * 131 + j * 257 + k * 1031 + 40000) % 65536; }
    static float valueF32(int i, int j, int k) { return i * 0.5f - j * 0.25f + k * 1.5f + 0.125f; }

    static ImagePlus stack(int bits, int nx, int ny, int nz) { return stack(bits, nx, ny, nz, 0); }

    // Slices k0 .. k0+nz-1 of the formula.
    static ImagePlus stack(int bits, int nx, int ny, int nz, int k0) {
        ImageStack st = new ImageStack(nx, ny);
        for (int k = k0; k < k0 + nz; k++) {
            ImageProcessor ip;
            if (bits == 8) ip = new ByteProcessor(nx, ny);
            else if (bits == 16) ip = new ShortProcessor(nx, ny);
            else ip = new FloatProcessor(nx, ny);
            for (int j = 0; j < ny; j++)
                for (int i = 0; i < nx; i++) {
                    if (bits == 8) ip.set(i, j, valueU8(i, j, k));
                    else if (bits == 16) ip.set(i, j, valueU16(i, j, k));
                    else ip.setf(i, j, valueF32(i, j, k));
                }
            st.addSlice("slice" + (k + 1), ip);
        }
        return new ImagePlus("fixture", st);
    }

    static void calibrate(ImagePlus imp, double pw, double ph, double pd, String unit) {
        Calibration c = imp.getCalibration();
        c.pixelWidth = pw;
        c.pixelHeight = ph;
        c.pixelDepth = pd;
        c.setUnit(unit);
        imp.setCalibration(c);
    }

    static void save(ImagePlus imp, String path) {
        FileSaver fs = new FileSaver(imp);
        boolean ok = imp.getStackSize() > 1 ? fs.saveAsTiffStack(path) : fs.saveAsTiff(path);
        if (!ok) throw new RuntimeException("ImageJ could not save " + path);
    }

    static void write(String dir) {
        new File(dir).mkdirs();
        Prefs.intelByteOrder = false;  // ImageJ's default: big-endian ("MM")
        ImagePlus a = stack(8, 13, 7, 5);
        calibrate(a, 0.7, 0.7, 2.5, "micron");
        save(a, dir + "/ij_u8.tif");

        ImagePlus b = stack(16, 11, 6, 4);
        calibrate(b, 0.5, 0.75, 1.25, "micron");
        save(b, dir + "/ij_u16.tif");

        ImagePlus c = stack(32, 9, 5, 3);
        calibrate(c, 4.0, 4.0, 4.0, "micron");
        save(c, dir + "/ij_f32.tif");

        ImagePlus d = stack(8, 6, 4, 3);  // pixelDepth 1: ImageJ writes no spacing=
        calibrate(d, 2.0, 2.0, 1.0, "micron");
        save(d, dir + "/ij_depth1.tif");

        ImagePlus e = stack(8, 5, 4, 2);
        calibrate(e, 0.004, 0.004, 0.006, "mm");
        save(e, dir + "/ij_mm.tif");

        ImagePlus f = stack(16, 5, 4, 2);
        calibrate(f, 700.0, 700.0, 1400.0, "nm");
        save(f, dir + "/ij_nm.tif");

        ImagePlus g = stack(8, 10, 8, 1);
        calibrate(g, 3.0, 3.0, 3.0, "micron");
        save(g, dir + "/ij_single.tif");

        ImagePlus h = stack(8, 7, 3, 3);  // no calibration at all
        save(h, dir + "/ij_uncalibrated.tif");

        Prefs.intelByteOrder = true;
        ImagePlus l = stack(16, 10, 9, 6);
        calibrate(l, 1.5, 1.5, 3.0, "micron");
        save(l, dir + "/ij_u16_little_endian.tif");
        ImagePlus m = stack(32, 8, 8, 4);
        calibrate(m, 0.25, 0.25, 0.5, "micron");
        save(m, dir + "/ij_f32_little_endian.tif");
        Prefs.intelByteOrder = false;

        // A folder of single slices named slice_1 .. slice_12: only a natural
        // sort puts slice_10 after slice_9.
        new File(dir + "/ij_folder").mkdirs();
        for (int k = 0; k < 12; k++) {
            ImagePlus s = stack(8, 6, 5, 1, k);
            calibrate(s, 2.0, 2.0, 2.0, "micron");
            save(s, dir + "/ij_folder/slice_" + (k + 1) + ".tif");
        }
    }

    static ImagePlus open(String in) {
        ImagePlus imp = IJ.openImage(in);
        if (imp == null) throw new RuntimeException("ImageJ could not open " + in);
        return imp;
    }

    static long fnv1a(ImagePlus imp) {
        long h = 0xcbf29ce484222325L;
        ImageStack st = imp.getStack();
        for (int k = 1; k <= st.getSize(); k++) {
            Object px = st.getPixels(k);
            if (px instanceof byte[]) {
                for (byte b : (byte[]) px) h = (h ^ (b & 0xFF)) * 0x100000001b3L;
            } else if (px instanceof short[]) {
                for (short v : (short[]) px) {
                    h = (h ^ (v & 0xFF)) * 0x100000001b3L;
                    h = (h ^ ((v >>> 8) & 0xFF)) * 0x100000001b3L;
                }
            } else {
                for (float f : (float[]) px) {
                    int v = Float.floatToRawIntBits(f);
                    for (int b = 0; b < 4; b++) h = (h ^ ((v >>> (8 * b)) & 0xFF)) * 0x100000001b3L;
                }
            }
        }
        return h;
    }

    static String describe(ImagePlus imp) {
        Calibration c = imp.getCalibration();
        return imp.getWidth() + " " + imp.getHeight() + " " + imp.getStackSize() + " " + imp.getBitDepth() + " "
            + c.pixelWidth + " " + c.pixelHeight + " " + c.pixelDepth + " " + c.getUnit() + " "
            + Long.toHexString(fnv1a(imp));
    }

    static void read(String in, String out) throws IOException {
        ImagePlus imp = open(in);
        try (PrintWriter w = new PrintWriter(out + ".txt", "UTF-8")) {
            w.println(describe(imp));
        }
        ImageStack st = imp.getStack();
        int bytes = imp.getBitDepth() / 8;
        try (OutputStream os = new BufferedOutputStream(new FileOutputStream(out + ".raw"), 1 << 20)) {
            for (int k = 1; k <= st.getSize(); k++) {
                ImageProcessor ip = st.getProcessor(k);
                for (int j = 0; j < imp.getHeight(); j++)
                    for (int i = 0; i < imp.getWidth(); i++) {
                        int v = bytes == 4 ? Float.floatToRawIntBits(ip.getf(i, j)) : ip.get(i, j);
                        for (int b = 0; b < bytes; b++) os.write((v >>> (8 * b)) & 0xFF);
                    }
            }
        }
    }

    public static void main(String[] args) throws Exception {
        if (args.length == 2 && args[0].equals("write")) {
            write(args[1]);
        } else if (args.length >= 3 && args.length % 2 == 1 && args[0].equals("read")) {
            for (int a = 1; a < args.length; a += 2) read(args[a], args[a + 1]);
        } else if (args.length >= 2 && args[0].equals("checksum")) {
            for (int a = 1; a < args.length; a++) System.out.println(args[a] + " " + describe(open(args[a])));
        } else {
            System.err.println("usage: ImageJFixtures write OUTDIR | read IN OUT [IN OUT ...] | checksum IN [IN ...]");
            System.exit(2);
        }
        System.exit(0);
    }
}
