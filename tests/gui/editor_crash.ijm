// GUI test of the editor's crash recovery (issue 10, item 3), run twice by editor_crash.sh.
// Argument "OUT session": a phantom is generated and segmented, Edit Beads opens its
// interactive editor on the tomograph, and two beads seen on one slice are chosen;
// OUT/ready then holds "X1 Y1 ID1 X2 Y2 ID2 R2_UM VOXEL_UM BEADS_CSV" (screen points of
// their centres) for editor_crash.sh to edit them with mouse and keys and kill the JVM.
// Argument "OUT restore": in a new ImageJ, Edit Beads reopens the list with the answer
// the dialog offers when a journal holds unsaved edits, journal=restore, and the session
// must hold every edit (ID1 deleted, ID2 resized); it is then saved and OUT/restored
// written with "COUNT LOG_LINE" for the script to check the CSV.
a = split(getArgument(), " ");
out = a[0];
function failed(msg) { File.saveString(msg, out + "/failed"); exit(msg); }
csv = out + "/beads.csv";
if (a[1] == "session") {
    ph = out + "/phantom";
    setBatchMode(true);
    run("Generate Phantom", "preset=tiny seed=3 output=[" + ph + "] voxel_size=0");
    close("*");
    setBatchMode(false);
    run("Segment Beads", "tomogram=[" + ph + "/tomogram.tif] output=[" + csv + "] voxel_size=[] downsample=0 threads=0 report=[] stages=[] more=[] refine open");
    if (nImages != 1) failed("Segment Beads opened " + nImages + " images");
    n = Table.size("Beads");
    // Two beads whose centres lie within a third of a radius of one slice, apart in x-y.
    i1 = -1; i2 = -1;
    for (i = 0; i < n && i2 < 0; i++) for (j = i + 1; j < n && i2 < 0; j++) {
        zi = Table.get("z_um", i, "Beads"); zj = Table.get("z_um", j, "Beads");
        ri = Table.get("r_um", i, "Beads"); rj = Table.get("r_um", j, "Beads");
        dx = Table.get("x_um", i, "Beads") - Table.get("x_um", j, "Beads");
        dy = Table.get("y_um", i, "Beads") - Table.get("y_um", j, "Beads");
        if (abs(zi - zj) < 0.3 * minOf(ri, rj) && sqrt(dx * dx + dy * dy) > 1.5 * (ri + rj)) { i1 = i; i2 = j; }
    }
    if (i2 < 0) failed("no two beads on one slice");
    id1 = Table.get("id", i1, "Beads"); id2 = Table.get("id", i2, "Beads");
    x1 = Table.get("x_um", i1, "Beads"); y1 = Table.get("y_um", i1, "Beads"); z1 = Table.get("z_um", i1, "Beads");
    x2 = Table.get("x_um", i2, "Beads"); y2 = Table.get("y_um", i2, "Beads"); r2 = Table.get("r_um", i2, "Beads");
    selectImage(1);
    run("Edit Beads", "beads=[" + csv + "] image=[" + ph + "/tomogram.tif] voxel_size=[] container=[] journal=restore");
    run("In [+]");
    run("In [+]");
    getVoxelSize(sx, sy, sz, unit);
    setSlice(floor(z1 / sz) + 1);
    wait(300);
    p1 = call("org.tomodem.ij.MacroFunctions.screenPoint", "" + x1, "" + y1);
    p2 = call("org.tomodem.ij.MacroFunctions.screenPoint", "" + x2, "" + y2);
    if (p1 == "" || p2 == "") failed("the tomograph has no window");
    File.saveString(p1 + " " + id1 + " " + p2 + " " + id2 + " " + d2s(r2, 9) + " " + d2s(sx, 9) + " " + csv, out + "/ready");
} else if (a[1] == "restore") {
    setBatchMode(true);
    before = split(File.openAsString(csv), "\n");
    run("Edit Beads", "beads=[" + csv + "] image=[] voxel_size=[] container=[] journal=restore");
    logText = getInfo("log");
    at = indexOf(logText, "Edit Beads: restored ");
    if (at < 0) failed("reopening did not restore the journal; log: " + logText);
    line = substring(logText, at, indexOf(logText, "\n", at));
    count = call("org.tomodem.ij.EditBeads.count", csv);
    run("Edit Beads", "beads=[" + csv + "] action=save");
    File.saveString(count + " " + line, out + "/restored");
} else {
    failed("usage: editor_crash.ijm \"OUT session|restore\"");
}
