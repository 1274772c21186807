// GUI smoke test, run by smoke.sh in a visible ImageJ on a virtual screen: the TomoDEM
// commands sit under Plugins>TomoDEM, a calibrated stack opens through Open Tomograph in an
// image window, and About TomoDEM opens its window; writes OUT/ready (or OUT/failed).
// Then it runs Open Tomograph as a person would (its dialog waits for smoke.sh to press
// Enter) on OUT/corrupt.tif, which must end in an error dialog titled "Open Tomograph",
// after which ImageJ carries on. Argument: the output folder.
out = getArgument();
function failed(msg) {
    File.saveString(msg, out + "/failed");
    exit;
}
for (i = 0; i < 2; i++) {
    label = newArray("About TomoDEM", "Open Tomograph...");
    where = call("org.tomodem.testing.MenuPath.of", label[i]);
    if (where != "Plugins>TomoDEM") failed(label[i] + " is under '" + where + "', not Plugins>TomoDEM");
}

// A 160 x 120 x 12 8-bit stack with a bright ball, written by ImageJ itself.
setBatchMode(true);
newImage("ball", "8-bit black", 160, 120, 12);
for (k = 1; k <= 12; k++) {
    setSlice(k);
    r = 40 - 5 * abs(k - 6.5);
    setColor(40 + 15 * k);
    fillOval(80 - r, 60 - r, 2 * r, 2 * r);
}
setVoxelSize(25, 25, 25, "micron");
path = out + "/smoke.tif";
saveAs("Tiff", path);
close();
setBatchMode(false);

run("Open Tomograph...", "path=[" + path + "] load=auto");
if (getTitle() != "smoke.tif") failed("Open Tomograph opened '" + getTitle() + "'");
getVoxelSize(w, h, d, unit);
if (abs(w - 25) > 1e-3 || abs(d - 25) > 1e-9) failed("voxel size " + w + " x " + h + " x " + d);
setSlice(6);
if (getPixel(80, 60) != 40 + 15 * 6) failed("centre of slice 6 reads " + getPixel(80, 60));
run("In [+]");
run("About TomoDEM");
File.saveString("ok: " + getTitle() + " slice 6, voxel " + w + " " + unit, out + "/ready");

// Not a macro call: IJ.runPlugIn runs the command as the menu does, with its dialog.
call("ij.IJ.runPlugIn", "org.tomodem.ij.OpenTomograph", out + "/corrupt.tif");
File.saveString("ImageJ carried on after the error", out + "/after_error");
