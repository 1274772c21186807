package org.tomodem.core;

/**
 * What a TIFF stack holds, as the native reader sees it: dimensions (x = columns, y = rows,
 * z = slices), voxel type and the voxel size in micrometres (CONTRACT.md: voxel (i, j, k) has
 * its centre at ((i+0.5) sx, (j+0.5) sy, (k+0.5) sz) um).
 */
public final class TiffInfo {
    private final String path;
    private final long width, height, depth;
    private final String voxelType;
    private final int bitDepth;
    private final double spacingX, spacingY, spacingZ;
    private final boolean calibrated;
    private final String unit;
    private final boolean contiguous;

    /** Made by the native reader; the argument order is fixed by native/jni. */
    public TiffInfo(String path, long width, long height, long depth, String voxelType,
            int bitDepth, double spacingX, double spacingY, double spacingZ, boolean calibrated,
            String unit, boolean contiguous) {
        this.path = path;
        this.width = width;
        this.height = height;
        this.depth = depth;
        this.voxelType = voxelType;
        this.bitDepth = bitDepth;
        this.spacingX = spacingX;
        this.spacingY = spacingY;
        this.spacingZ = spacingZ;
        this.calibrated = calibrated;
        this.unit = unit;
        this.contiguous = contiguous;
    }

    public String path() { return path; }

    /** Columns (nx). */
    public long width() { return width; }

    /** Rows (ny). */
    public long height() { return height; }

    /** Slices (nz). */
    public long depth() { return depth; }

    /** The native type name, as tomodem::to_string(VoxelType) spells it. */
    public String voxelType() { return voxelType; }

    /** 8, 16 (unsigned) or 32 (float). */
    public int bitDepth() { return bitDepth; }

    /** Voxel size along x in micrometres. */
    public double spacingX() { return spacingX; }

    public double spacingY() { return spacingY; }

    public double spacingZ() { return spacingZ; }

    /** True if the file carried a unit and resolution; otherwise the spacing is 1 um. */
    public boolean calibrated() { return calibrated; }

    /** The unit as written in the file ("micron", "um", "mm", ...), empty if none. */
    public String unit() { return unit; }

    /** ImageJ's contiguous layout (one page header, then every slice back to back). */
    public boolean contiguous() { return contiguous; }

    public long sliceVoxels() { return width * height; }

    public long bytes() { return width * height * depth * (bitDepth / 8); }

    @Override
    public String toString() {
        return width + "x" + height + "x" + depth + " " + voxelType + ", voxel " + spacingX
                + " x " + spacingY + " x " + spacingZ + " um" + (calibrated ? "" : " (uncalibrated)");
    }
}
