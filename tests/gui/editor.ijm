// GUI test of the bead editor (issue 8, item 5), run by editor.sh in a visible ImageJ on a
// virtual screen: a phantom is generated and opened, Segment Beads draws its beads, and two
// touching beads are merged into one flagged bead (what an under-segmentation gives). The
// macro recorder is opened, Edit Beads opens on the tomograph at the slice of that bead, and
// OUT/ready then holds "SCREEN_X SCREEN_Y ID BEADS_CSV" for editor.sh to click it; OUT/pair
// holds "VOXEL_UM X1 Y1 Z1 X2 Y2 Z2", the two beads the split must give back.
// The macro then waits for OUT/dump and writes what the recorder holds to OUT/recorded.ijm.
// Argument: the output folder.
out = getArgument();
function failed(msg) { File.saveString(msg, out + "/failed"); exit; }
function dist(ax, ay, az, bx, by, bz) { return sqrt((ax - bx) * (ax - bx) + (ay - by) * (ay - by) + (az - bz) * (az - bz)); }
ph = out + "/phantom";
setBatchMode(true);
run("Generate Phantom", "preset=tiny seed=3 output=[" + ph + "] voxel_size=0");
close("*");
setBatchMode(false);
csv = out + "/beads.csv";
run("Segment Beads", "tomogram=[" + ph + "/tomogram.tif] output=[" + csv + "] voxel_size=[] downsample=0 threads=0 report=[] stages=[] more=[] refine open");
if (nImages != 1) failed("Segment Beads opened " + nImages + " images");
if (Overlay.size == 0) failed("no beads drawn over the tomograph");
n = Table.size("Beads");
a = -1; b = -1;
for (i = 0; i < n && a < 0; i++) {
    if (Table.getString("status", i, "Beads") != "auto") continue;
    for (j = i + 1; j < n && a < 0; j++) {
        if (Table.getString("status", j, "Beads") != "auto") continue;
        d = dist(Table.get("x_um", i, "Beads"), Table.get("y_um", i, "Beads"), Table.get("z_um", i, "Beads"),
                 Table.get("x_um", j, "Beads"), Table.get("y_um", j, "Beads"), Table.get("z_um", j, "Beads"));
        if (d < 1.02 * (Table.get("r_um", i, "Beads") + Table.get("r_um", j, "Beads"))) { a = i; b = j; }
    }
}
if (a < 0) failed("no two auto beads in contact");
getVoxelSize(sx, sy, sz, unit);
pair = "" + sx;
for (q = 0; q < 2; q++) {
    r = a; if (q == 1) r = b;
    pair = pair + " " + Table.get("x_um", r, "Beads") + " " + Table.get("y_um", r, "Beads") + " " + Table.get("z_um", r, "Beads");
}
File.saveString(pair, out + "/pair");
id = Table.get("id", a, "Beads");
id2 = Table.get("id", b, "Beads");
run("Edit Beads", "beads=[" + csv + "] action=merge id=" + id + " id2=" + id2);
run("Edit Beads", "beads=[" + csv + "] action=status id=" + id + " status=flagged");
run("Edit Beads", "beads=[" + csv + "] action=save");
for (i = 0; i < Table.size("Beads"); i++) if (Table.get("id", i, "Beads") == id) row = i;
x = Table.get("x_um", row, "Beads"); y = Table.get("y_um", row, "Beads"); z = Table.get("z_um", row, "Beads");
run("Record...");
selectImage(1);
run("Edit Beads", "beads=[" + csv + "] image=[" + ph + "/tomogram.tif] voxel_size=[] container=[" + ph + "/container.json] journal=restore");
for (zoom = 0; zoom < 4; zoom++) run("In [+]");
setSlice(floor(z / sz) + 1);
wait(300);
p = call("org.tomodem.ij.MacroFunctions.screenPoint", "" + x, "" + y);
if (p == "") failed("the tomograph has no window");
File.saveString(p + " " + id + " " + csv, out + "/ready");
// editor.sh clicks, splits and saves, then asks for the recorder's text.
for (t = 0; t < 1700 && !File.exists(out + "/dump"); t++) wait(100);
File.saveString(call("org.tomodem.ij.EditBeads.recorded"), out + "/recorded.ijm");
