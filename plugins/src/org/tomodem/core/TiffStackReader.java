package org.tomodem.core;

/**
 * An open TIFF stack read slice by slice through the native reader, so a stack larger than the
 * heap can be streamed (an ImageJ virtual stack sits on it). It owns a native handle: close it,
 * or use try-with-resources. Thread-safe: reads are serialised.
 *
 * <pre>
 *   try (TiffStackReader r = TiffStackReader.open("scan.tif")) {
 *       short[] slice = (short[]) r.readSlice(0);   // 16-bit stack, slice k = 0 (the lowest)
 *   }
 * </pre>
 */
public final class TiffStackReader implements AutoCloseable {
    private long handle;
    private final TiffInfo info;

    private TiffStackReader(long handle, TiffInfo info) {
        this.handle = handle;
        this.info = info;
    }

    /**
     * Opens a stack. A corrupt, truncated or unsupported file gives IllegalArgumentException or
     * NativeException with the core's message naming the file and the reason.
     */
    public static TiffStackReader open(String path) {
        TomoDEM.checkInputPath(path, "path");
        NativeLibrary.load();
        long h = nativeOpen(path);
        try {
            TiffInfo info = nativeInfo(h);
            if (info.width() * info.height() > Integer.MAX_VALUE || info.depth() > Integer.MAX_VALUE) {
                throw new IllegalArgumentException(path + ": " + info.width() + "x" + info.height()
                        + " slices are too large for a Java array");
            }
            return new TiffStackReader(h, info);
        } catch (RuntimeException | Error e) {
            nativeClose(h);
            throw e;
        }
    }

    public TiffInfo info() {
        return info;
    }

    /** A new array (byte[], short[] or float[] by bit depth) holding slice k (0-based). */
    public Object readSlice(int k) {
        int n = (int) info.sliceVoxels();
        Object pixels = info.bitDepth() == 8 ? new byte[n]
                : info.bitDepth() == 16 ? (Object) new short[n] : (Object) new float[n];
        readSlice(k, pixels);
        return pixels;
    }

    /**
     * Reads slice k (0-based, slice 0 is the lowest) into pixels: byte[] for 8-bit, short[]
     * (unsigned values) for 16-bit, float[] for 32-bit, of length width * height.
     */
    public synchronized void readSlice(int k, Object pixels) {
        if (handle == 0) throw new IllegalStateException(info.path() + ": reader is closed");
        if (k < 0 || k >= info.depth()) {
            throw new IllegalArgumentException("slice " + k + " is outside 0.." + (info.depth() - 1)
                    + " of " + info.path());
        }
        checkPixels(pixels);
        nativeReadSlices(handle, k, 1, pixels);
    }

    private void checkPixels(Object pixels) {
        int length;
        int bits;
        if (pixels instanceof byte[]) { length = ((byte[]) pixels).length; bits = 8; }
        else if (pixels instanceof short[]) { length = ((short[]) pixels).length; bits = 16; }
        else if (pixels instanceof float[]) { length = ((float[]) pixels).length; bits = 32; }
        else {
            throw new IllegalArgumentException("pixels must be byte[], short[] or float[], not "
                    + (pixels == null ? "null" : pixels.getClass().getSimpleName()));
        }
        if (bits != info.bitDepth()) {
            throw new IllegalArgumentException(info.path() + " is " + info.bitDepth()
                    + "-bit; a " + bits + "-bit array cannot hold its slices");
        }
        if (length != info.sliceVoxels()) {
            throw new IllegalArgumentException("pixels has " + length + " elements, a slice of "
                    + info.path() + " has " + info.sliceVoxels());
        }
    }

    public synchronized boolean isOpen() {
        return handle != 0;
    }

    /** Releases the native reader; later reads throw IllegalStateException. Idempotent. */
    @Override
    public synchronized void close() {
        if (handle != 0) {
            long h = handle;
            handle = 0;
            nativeClose(h);
        }
    }

    static native TiffInfo nativeReadInfo(String path);

    private static native long nativeOpen(String path);

    private static native TiffInfo nativeInfo(long handle);

    private static native void nativeReadSlices(long handle, long k0, long count, Object pixels);

    private static native void nativeClose(long handle);
}
