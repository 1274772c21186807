// GUI test of the bead editor (issue 8, item 5), run by editor.sh in a visible ImageJ on a
// virtual screen: a phantom is generated and opened, Segment Beads draws its beads, Edit Beads
// opens on it, and the slice through a flagged bead is shown; OUT/ready then holds
// "SCREEN_X SCREEN_Y ID BEADS_CSV" for editor.sh to click that bead. (If segmentation flagged
// none, the first bead is flagged through the Edit Beads macro action, so there is one.)
// Argument: the output folder.
out = getArgument();
function failed(msg) { File.saveString(msg, out + "/failed"); exit; }
ph = out + "/phantom";
setBatchMode(true);
run("Generate Phantom", "preset=tiny seed=2 output=[" + ph + "] voxel_size=0");
close("*");
setBatchMode(false);
csv = out + "/beads.csv";
run("Segment Beads", "tomogram=[" + ph + "/tomogram.tif] output=[" + csv + "] voxel_size=[] downsample=0 threads=0 report=[] stages=[] more=[] refine open");
if (nImages != 1) failed("Segment Beads opened " + nImages + " images");
if (Overlay.size == 0) failed("no beads drawn over the tomograph");
id = -1;
for (i = 0; i < Table.size("Beads") && id < 0; i++) if (Table.getString("status", i, "Beads") == "flagged") id = Table.get("id", i, "Beads");
if (id < 0) {
    id = Table.get("id", 0, "Beads");
    run("Edit Beads", "beads=[" + csv + "] action=status id=" + id + " status=flagged");
    run("Edit Beads", "beads=[" + csv + "] action=save");
}
for (i = 0; i < Table.size("Beads"); i++) if (Table.get("id", i, "Beads") == id) row = i;
x = Table.get("x_um", row, "Beads"); y = Table.get("y_um", row, "Beads"); z = Table.get("z_um", row, "Beads");
selectImage(1);
run("Edit Beads", "beads=[" + csv + "] image=[" + ph + "/tomogram.tif] voxel_size=[] container=[] journal=restore");
for (zoom = 0; zoom < 4; zoom++) run("In [+]");
getVoxelSize(sx, sy, sz, unit);
setSlice(floor(z / sz) + 1);
wait(300);
p = call("org.tomodem.ij.MacroFunctions.screenPoint", "" + x, "" + y);
if (p == "") failed("the tomograph has no window");
File.saveString(p + " " + id + " " + csv, out + "/ready");
