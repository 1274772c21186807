package org.tomodem.ij;

import ij.ImagePlus;
import ij.VirtualStack;
import ij.process.ByteProcessor;
import ij.process.FloatProcessor;
import ij.process.ImageProcessor;
import ij.process.ShortProcessor;

import org.tomodem.core.TiffInfo;
import org.tomodem.core.TiffStackReader;

/**
 * A read-only virtual stack whose slices come from the native TIFF reader on demand, so a
 * tomograph larger than the heap opens at once and only the slices on screen are in memory.
 * ImageJ's slice n (1-based) is the core's slice k = n - 1. The reader is closed when the
 * image is flushed, which closing its window does ({@link #closeWith}); the reader of an image
 * that never had a window (batch mode) is closed when the JVM ends.
 */
public class NativeVirtualStack extends VirtualStack {
    private final TiffStackReader reader;
    private final TiffInfo info;

    public NativeVirtualStack(TiffStackReader reader) {
        super((int) reader.info().width(), (int) reader.info().height(), null, null);
        this.reader = reader;
        this.info = reader.info();
    }

    @Override
    public ImageProcessor getProcessor(int n) {
        Object pixels = reader.readSlice(n - 1);
        int w = (int) info.width();
        int h = (int) info.height();
        switch (info.bitDepth()) {
            case 8: return new ByteProcessor(w, h, (byte[]) pixels, null);
            case 16: return new ShortProcessor(w, h, (short[]) pixels, null);
            default: return new FloatProcessor(w, h, (float[]) pixels, null);
        }
    }

    @Override
    public Object getPixels(int n) {
        return reader.readSlice(n - 1);
    }

    @Override
    public void setPixels(Object pixels, int n) {
        // Read-only: edits of a virtual slice are not written back (as for ImageJ's own).
    }

    @Override
    public int getSize() {
        return (int) info.depth();
    }

    @Override
    public int size() {
        return getSize();
    }

    @Override
    public int getBitDepth() {
        return info.bitDepth();
    }

    @Override
    public String getSliceLabel(int n) {
        return "z" + (n - 1);
    }

    @Override
    public void deleteSlice(int n) {
        throw new IllegalArgumentException("slices of the virtual tomograph " + info.path()
                + " cannot be deleted; duplicate it first");
    }

    @Override
    public String getDirectory() {
        return null;
    }

    @Override
    public String getFileName(int n) {
        return null;
    }

    /** The native reader behind the stack. */
    public TiffStackReader reader() {
        return reader;
    }

    /** Closes the reader when imp is closed (ImageJ then flushes it and tells its listeners). */
    public void closeWith(final ImagePlus imp) {
        ImagePlus.addImageListener(new ij.ImageListener() {
            @Override
            public void imageOpened(ImagePlus i) {}

            @Override
            public void imageUpdated(ImagePlus i) {}

            @Override
            public void imageClosed(ImagePlus i) {
                if (i == imp) {
                    reader.close();
                    ImagePlus.removeImageListener(this);
                }
            }
        });
    }
}
