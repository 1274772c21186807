// TomoDEM full pipeline as the macro recorder records it from the Plugins>TomoDEM menu:
//   tomograph (or a generated phantom) -> Segment Beads -> Fit Container -> Simulate DEM
//   -> Compare Configurations, every result written to one folder.
// Argument: "FOLDER [preset=NAME] [seed=N] [scene=S4_5] [hole=container]" (hole=container keeps
// the fitted hole radius instead of the scene preset's). If FOLDER/tomogram.tif exists it is
// segmented; otherwise Generate Phantom writes one there first (preset tiny by default), with
// the packing after opening, so the simulation can be compared with the "after" truth.
// Run headless:  ./tomodem macro macros/pipeline.ijm "/data/run1 preset=small"
args = split(getArgument(), " ");
if (args.length < 1 || args[0] == "") exit("usage: ./tomodem macro macros/pipeline.ijm \"FOLDER [preset=NAME] [seed=N] [scene=PRESET] [hole=container]\"");
dir = args[0];
preset = "tiny"; seed = "1"; scene = "S4_5"; keep = "";
for (i = 1; i < args.length; i++) {
    kv = split(args[i], "=");
    if (kv.length != 2) exit("pipeline.ijm: bad argument '" + args[i] + "' (want key=value)");
    if (kv[0] == "preset") preset = kv[1];
    else if (kv[0] == "seed") seed = kv[1];
    else if (kv[0] == "scene") scene = kv[1];
    else if (kv[0] == "hole" && kv[1] == "container") keep = " keep_hole";
    else exit("pipeline.ijm: unknown argument '" + kv[0] + "' (preset, seed, scene, hole)");
}
File.makeDirectory(dir);
setBatchMode(true);
tomogram = dir + "/tomogram.tif";
generated = !File.exists(tomogram);

// 1. The tomograph: a phantom with its ground truth when none is there.
if (generated)
    run("Generate Phantom", "preset=" + preset + " seed=" + seed + " output=[" + dir + "] voxel_size=0 after_opening");

// 2. Segment Beads: the whole detection chain; the beads as the table "Beads".
run("Segment Beads", "tomogram=[" + tomogram + "] output=[" + dir + "/beads.csv] voxel_size=[] downsample=0 threads=0 report=[" + dir + "/report.json] stages=[] more=[] refine");
nBeads = Table.size("Beads");
nFlagged = 0;
for (i = 0; i < nBeads; i++) if (Table.getString("status", i, "Beads") == "flagged") nFlagged++;

// 3. Fit Container to the beads that touch the wall and the bottom.
run("Fit Container", "beads=[" + dir + "/beads.csv] output=[" + dir + "/container.json] image=[] hole_radius=0 residuals=[]");
radius = Table.get("radius_um", 0, "Container");

// 4. Simulate DEM: the paper's protocol with a Table II preset (settle closed, then open).
run("Simulate DEM", "scene=[] beads=[" + dir + "/beads.csv] container=[" + dir + "/container.json] preset=" + scene + keep + " seed=1 output=[" + dir + "/sim] threads=0");
jammed = Table.get("jammed", 0, "Simulation");
discharged = Table.get("discharged", 0, "Simulation");

// 5. Compare Configurations: the simulated end state against the tomograph after opening
//    (the phantom's truth), or against the segmented start when there is none.
reference = dir + "/truth_after.csv";
pair = "position";
if (!File.exists(reference)) { reference = dir + "/beads.csv"; pair = "id"; }
run("Compare Configurations", "reference=[" + reference + "] other=[" + dir + "/sim/final.csv] pair=" + pair + " json=[" + dir + "/compare.json] pairs=[" + dir + "/pairs.csv]");
eta = Table.get("eta_um", 0, "Compare");
matched = Table.get("matched", 0, "Compare");

source = "";
if (generated) source = " (phantom " + preset + ", seed " + seed + ")";
summary = "tomogram " + tomogram + source + "\n"
    + "beads " + nBeads + " (" + nFlagged + " flagged)\n"
    + "container radius_um " + d2s(radius, 2) + "\n"
    + "simulation " + scene + ": jammed " + jammed + ", discharged " + discharged + "\n"
    + "compare with " + File.getName(reference) + ": matched " + matched + ", eta_um " + d2s(eta, 2) + "\n";
File.saveString(summary, dir + "/pipeline.txt");
print("TomoDEM pipeline wrote " + dir + ":");
print(summary);
