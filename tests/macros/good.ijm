// Must succeed under `./tomodem macro`: the TomoDEM menu is installed, About TomoDEM
// reports the core's version, and a calibrated 16-bit stack that ImageJ writes opens through
// Open Tomograph with its calibration and voxel values, in memory and as a virtual stack.
// Argument: a folder for the test stack.
out = getArgument();
if (out == "") exit("usage: good.ijm OUTDIR");
setBatchMode(true);

List.setCommands;
if (List.get("About TomoDEM") == "") exit("About TomoDEM is not in the menus");
if (List.get("Open Tomograph...") == "") exit("Open Tomograph... is not in the menus");

v = call("org.tomodem.ij.AboutTomoDEM.version");
run("About TomoDEM");
if (indexOf(getInfo("log"), "TomoDEM " + v) < 0) exit("About TomoDEM did not log 'TomoDEM " + v + "'");

newImage("scan", "16-bit black", 32, 24, 6);
for (k = 1; k <= 6; k++) {
    setSlice(k);
    setPixel(3, 4, 1000 * k + 7);
    setPixel(31, 23, 60000);
}
setVoxelSize(7.5, 7.5, 15, "micron");
path = out + File.separator + "scan16.tif";
saveAs("Tiff", path);
close();

run("Open Tomograph...", "path=[" + path + "] load=memory");
getVoxelSize(w, h, d, unit);
if (abs(w - 7.5) > 1e-4 || abs(h - 7.5) > 1e-4 || abs(d - 15) > 1e-9 || (unit != "micron" && unit != "microns"))
    exit("calibration read back as " + w + " x " + h + " x " + d + " " + unit);
if (nSlices != 6 || bitDepth() != 16 || is("Virtual Stack")) exit("wrong stack: " + nSlices + " slices, " + bitDepth() + "-bit");
setSlice(4);
if (getPixel(3, 4) != 4007 || getPixel(31, 23) != 60000) exit("slice 4 reads " + getPixel(3, 4) + ", " + getPixel(31, 23));
close();

run("Open Tomograph...", "path=[" + path + "] load=virtual");
if (!is("Virtual Stack")) exit("load=virtual did not give a virtual stack");
setSlice(6);
if (getPixel(3, 4) != 6007) exit("virtual slice 6 reads " + getPixel(3, 4));
close();
print("good.ijm: all checks passed (TomoDEM " + v + ")");
