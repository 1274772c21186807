// A split where the tomograph holds no glass (a bead added by hand in the air) fails with the
// native message naming the bead and "empty region", as a macro error (exit 1), and changes
// nothing. Argument: a work folder.
out = getArgument();
setBatchMode(true);
dir = out + "/split_empty";
File.makeDirectory(out);
File.makeDirectory(dir);
ph = dir + "/phantom";
run("Generate Phantom", "preset=tiny seed=3 output=[" + ph + "] voxel_size=0");
close("*");
csv = dir + "/beads.csv";
journal = dir + "/beads.edits.jsonl";
if (File.exists(journal)) deleted = File.delete(journal);
// Near the tiny phantom's corner, outside its container (radius 1.1 mm): no glass.
File.saveString("id,x_um,y_um,z_um,r_um,status\n41,150,150,1500,250,flagged\n", csv);
run("Edit Beads", "beads=[" + csv + "] action=split id=41 k=2 image=[" + ph + "/tomogram.tif]");
print("not reached");
