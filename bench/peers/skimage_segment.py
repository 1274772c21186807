#!/usr/bin/python3
"""Peer detection pipeline for the benchmarks: scikit-image + SciPy.

The textbook bead segmentation (as in the scikit-image watershed gallery),
so `tomodem segment` is timed and scored against a well-known baseline on the
same tomogram: Gaussian denoise, Otsu threshold, exact Euclidean distance
transform (scipy.ndimage), peak_local_max markers at least ~0.6 bead radius
apart, marker watershed on -EDT, then per region the centroid and the
volume-equivalent radius r = (3V / 4 pi)^(1/3). Writes the contract CSV
(id,x_um,y_um,z_um,r_um,status) in micrometres, voxel centres at (i+0.5)*s.

usage: skimage_segment.py TOMOGRAM.tif OUT.csv --voxel-um S --bead-radius-um R [--downsample K] [--container C.json]
"""
import argparse
import json
import sys

import numpy as np
import tifffile
from scipy import ndimage as ndi
from skimage.feature import peak_local_max
from skimage.filters import gaussian, threshold_otsu
from skimage.measure import regionprops
from skimage.segmentation import watershed


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("tomogram")
    ap.add_argument("out")
    ap.add_argument("--voxel-um", type=float, required=True)
    ap.add_argument("--bead-radius-um", type=float, required=True,
                    help="expected bead radius: sets the marker spacing and size filter")
    ap.add_argument("--downsample", type=int, default=1)
    ap.add_argument("--container", help="container JSON: segment only inside it")
    a = ap.parse_args()
    vol = tifffile.imread(a.tomogram).astype(np.float32)  # (z, y, x)
    k = a.downsample
    if k > 1:  # block means, like tomodem segment --downsample
        nz, ny, nx = (s // k * k for s in vol.shape)
        vol = vol[:nz, :ny, :nx].reshape(nz // k, k, ny // k, k, nx // k, k).mean(axis=(1, 3, 5))
    s = a.voxel_um * k
    r_vox = a.bead_radius_um / s
    smooth = gaussian(vol, sigma=1.0, preserve_range=True)
    inside = np.ones(smooth.shape, dtype=bool)
    if a.container:
        # the textbook pipeline has no wall model: give it the true container
        # (an advantage over tomodem segment, which estimates it) and keep only
        # voxels inside the cylinder and above the bottom plane
        c = json.load(open(a.container))
        zz, yy, xx = np.meshgrid(*[(np.arange(n) + 0.5) * s for n in smooth.shape], indexing="ij")
        p0, ax = np.array(c["axis_point_um"]), np.array(c["axis_dir"]) / np.linalg.norm(c["axis_dir"])
        d = np.stack([xx - p0[0], yy - p0[1], zz - p0[2]], axis=-1)
        along = d @ ax
        radial = np.sqrt(np.maximum((d * d).sum(-1) - along ** 2, 0))
        b0, bn = np.array(c["bottom_point_um"]), np.array(c["bottom_normal"])
        height = np.stack([xx - b0[0], yy - b0[1], zz - b0[2]], axis=-1) @ bn
        hole = c.get("hole_radius_um", 0.0) + 0.0
        inside = (radial < c["radius_um"]) & ((height > 0) | (radial < hole))
        del zz, yy, xx, d, along, radial, height
    # Otsu over the voxels inside the container only: over the whole field the
    # bright wall and the air outside it dominate the histogram
    binary = (smooth > threshold_otsu(smooth[inside])) & inside
    binary = ndi.binary_opening(binary, iterations=1)
    dist = ndi.distance_transform_edt(binary)
    peaks = peak_local_max(dist, min_distance=max(1, int(round(0.6 * r_vox))),
                           threshold_abs=0.5 * r_vox, labels=binary.astype(np.int32), exclude_border=False)
    markers = np.zeros(dist.shape, dtype=np.int32)
    markers[tuple(peaks.T)] = np.arange(1, len(peaks) + 1)
    labels = watershed(-dist, markers, mask=binary)
    vmin, vmax = (4.0 / 3.0) * np.pi * (0.4 * r_vox) ** 3, (4.0 / 3.0) * np.pi * (2.0 * r_vox) ** 3
    rows = []
    for reg in regionprops(labels):
        if not (vmin <= reg.area <= vmax):
            continue  # wall pieces, noise specks
        z, y, x = reg.centroid
        r = (3.0 * reg.area / (4.0 * np.pi)) ** (1.0 / 3.0) * s
        rows.append(((x + 0.5) * s, (y + 0.5) * s, (z + 0.5) * s, r))
    with open(a.out + ".partial", "w") as f:
        f.write("id,x_um,y_um,z_um,r_um,status\n")
        for i, (x, y, z, r) in enumerate(rows, 1):
            f.write(f"{i},{x:.3f},{y:.3f},{z:.3f},{r:.3f},auto\n")
    import os
    os.replace(a.out + ".partial", a.out)
    print(f"skimage_segment: {len(rows)} beads", file=sys.stderr)


if __name__ == "__main__":
    main()
