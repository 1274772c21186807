// Every TomoDEM menu command headless (issue 8, items 1 and 5), on a generated phantom whose
// ground truth is known: each command is in Plugins>TomoDEM, runs from its macro options with
// no dialog, and writes and shows what it should, with stated tolerances. Commands whose
// native step this build lacks are skipped with a line saying so.
// Argument: a work folder.
out = getArgument();
if (out == "") exit("usage: suite_commands.ijm OUTDIR");
setBatchMode(true);
File.makeDirectory(out);
dir = out + "/commands";
File.makeDirectory(dir);
function check(ok, what) { if (!ok) exit("suite_commands.ijm: " + what); }
function has(cmd) { return call("org.tomodem.ij.MacroFunctions.hasCommand", cmd) == "1"; }
function jsonNumber(path, key) {
    s = File.openAsString(path);
    i = indexOf(s, "\"" + key + "\"");
    if (i < 0) exit("suite_commands.ijm: no " + key + " in " + path);
    s = substring(s, indexOf(s, ":", i) + 1);
    s = String.trim(s);
    e = 0;
    while (e < lengthOf(s) && indexOf("+-0123456789.eE", substring(s, e, e + 1)) >= 0) e++;
    return parseFloat(substring(s, 0, e));
}
skipped = "";

labels = newArray("Generate Phantom...", "Preprocess...", "Distance Map...", "Watershed 3D...", "Fit Spheres...",
    "Merge Over-segmentation...", "Optimize Spheres...", "Segment Beads...", "Edit Beads...", "Fit Container...",
    "Simulate DEM...", "Compare Configurations...", "Sensitivity Analysis...", "Render Beads...",
    "Export to LIGGGHTS...", "Microstructure...", "About TomoDEM");
List.setCommands;
for (i = 0; i < labels.length; i++) check((List.get(labels[i]) != ""), labels[i] + " is not in the menus");

// Generate Phantom: tomograph + truth, the truth as the table "Beads".
ph = dir + "/phantom";
run("Generate Phantom", "preset=tiny seed=3 output=[" + ph + "] voxel_size=0");
nTruth = Table.size("Beads");
meanR = 0;
for (i = 0; i < nTruth; i++) meanR += Table.get("r_um", i, "Beads") / nTruth;
check((nTruth >= 10), "the tiny phantom has " + nTruth + " beads");
check((File.exists(ph + "/tomogram.tif") && File.exists(ph + "/container.json")), "Generate Phantom wrote no tomogram/container");
check((nImages == 1 && nSlices > 10), "Generate Phantom did not open the tomograph");
getVoxelSize(sx, sy, sz, unit);
check((sx > 0 && sx == sy && sx == sz && (unit == "micron" || unit == "microns")), "phantom voxel " + sx + " x " + sz + " " + unit);
close("*");

// Segment Beads: beads within 10 % of the truth's count; 90 % of the truth matched within
// a quarter radius (Compare Configurations, pairing by position).
tomogram = ph + "/tomogram.tif";
run("Segment Beads", "tomogram=[" + tomogram + "] output=[" + dir + "/beads.csv] voxel_size= downsample=0 threads=0 report=[" + dir + "/report.json] stages=[" + dir + "/stages] more= refine open");
nBeads = Table.size("Beads");
check((abs(nBeads - nTruth) <= 0.1 * nTruth + 1), "Segment Beads found " + nBeads + " beads, the truth has " + nTruth);
check((Overlay.size > nBeads), "no bead overlay on the tomograph (" + Overlay.size + " elements)");
check((File.exists(dir + "/stages/labels.tif") && File.exists(dir + "/report.json")), "no stages or report");
close("*");
run("Compare Configurations", "reference=[" + ph + "/truth.csv] other=[" + dir + "/beads.csv] pair=position json=[" + dir + "/compare.json] pairs=[" + dir + "/pairs.csv]");
matched = Table.get("matched", 0, "Compare");
check((matched >= 0.9 * nTruth), "only " + matched + " of " + nTruth + " truth beads matched");
check((Table.size("Pairs") == matched), "the Pairs table has " + Table.size("Pairs") + " rows, matched " + matched);
truthR = jsonNumber(ph + "/container.json", "radius_um");

// Fit Container: the inner radius within 2 % of the phantom's.
run("Fit Container", "beads=[" + dir + "/beads.csv] output=[" + dir + "/container.json] image= hole_radius=0 residuals=");
fitR = Table.get("radius_um", 0, "Container");
check((abs(fitR - truthR) <= 0.02 * truthR), "fitted radius " + fitR + " um, the phantom's " + truthR);

// The stages one at a time, each image opened calibrated.
run("Preprocess", "tomogram=[" + tomogram + "] output=[" + dir + "/binary.tif] voxel_size= report= more= open");
check((bitDepth() == 8 && nSlices > 10), "Preprocess opened a " + bitDepth() + "-bit image");
getVoxelSize(bx, by, bz, unit);
check((bx == sx && bz == sz), "binary voxel " + bx + " x " + bz + ", the tomograph's " + sx);
run("Distance Map...", "binary=[" + dir + "/binary.tif] output=[" + dir + "/distance.tif] voxel_size= open");
check((bitDepth() == 32), "Distance Map opened a " + bitDepth() + "-bit image");
Stack.getStatistics(voxels, mean, min, max);
check((max > 0.5 * meanR && max < 1.5 * meanR), "largest distance " + max + " um for beads of mean radius " + meanR + " um");
run("Watershed 3D", "distance=[" + dir + "/distance.tif] output=[" + dir + "/labels.tif] h_um=0 bead_radius=0 voxel_size= open");
Stack.getStatistics(voxels, mean, min, max);
check((max >= 0.8 * nTruth), "watershed labels up to " + max + ", truth " + nTruth);
run("Fit Spheres", "labels=[" + dir + "/labels.tif] output=[" + dir + "/fit.csv] distance=[" + dir + "/distance.tif] gray= h_um=0 container= voxel_size=");
check((abs(Table.size("Beads") - nTruth) <= 0.15 * nTruth + 1), "Fit Spheres found " + Table.size("Beads") + ", truth " + nTruth);
close("*");

if (has("merge-spheres")) {
    run("Merge Over-segmentation", "labels=[" + dir + "/labels.tif] beads=[" + dir + "/fit.csv] output=[" + dir + "/merged.csv] distance=");
    check((Table.size("Beads") > 0), "Merge Over-segmentation left no beads");
} else skipped = skipped + " merge-spheres";
if (has("refine")) {
    run("Optimize Spheres", "beads=[" + dir + "/fit.csv] gray=[" + tomogram + "] output=[" + dir + "/refined.csv] container= voxel_size=");
    check((Table.size("Beads") > 0), "Optimize Spheres left no beads");
} else skipped = skipped + " refine";

// Simulate DEM from beads + container with a Table II preset.
if (has("scene") && has("simulate")) {
    run("Simulate DEM", "scene= beads=[" + dir + "/beads.csv] container=[" + dir + "/container.json] preset=S4_5 keep_hole seed=1 output=[" + dir + "/sim] threads=0");
    check((File.exists(dir + "/sim/final.csv") && File.exists(dir + "/sim/scene.json")), "Simulate DEM wrote no scene.json or final.csv");
    check((Table.size("Final beads") > 0 && Table.size("Final beads") <= nBeads), "Final beads: " + Table.size("Final beads"));
    steps = Table.get("steps", 0, "Simulation");
    check((steps >= 29990 && steps <= 30010), "the simulation ran " + steps + " steps, the protocol is 0.3 s / 10 us");
    run("Compare Configurations", "reference=[" + dir + "/beads.csv] other=[" + dir + "/sim/final.csv] pair=id json=[" + dir + "/sim_compare.json] pairs=");
    check((Table.get("matched", 0, "Compare") == Table.size("Final beads")), "pair=id did not match every simulated bead");
} else skipped = skipped + " scene/simulate";

if (has("microstructure")) {
    run("Microstructure", "beads=[" + dir + "/beads.csv] container=[" + dir + "/container.json] output=[" + dir + "/micro] plots");
    check((File.exists(dir + "/micro/summary.json")), "Microstructure wrote no summary.json");
} else skipped = skipped + " microstructure";
if (has("render")) {
    run("Render Beads", "beads=[" + dir + "/beads.csv] output=[" + dir + "/render.tif] like=[" + tomogram + "] voxel_size= container= open");
    check((getWidth() > 0 && nSlices > 10), "Render Beads opened no stack");
    close("*");
} else skipped = skipped + " render";
if (has("export-liggghts") && File.exists(dir + "/sim/scene.json")) {
    run("Export to LIGGGHTS", "scene=[" + dir + "/sim/scene.json] output=[" + dir + "/liggghts]");
    check((getFileList(dir + "/liggghts").length > 0), "Export to LIGGGHTS wrote nothing");
} else skipped = skipped + " export-liggghts";
if (has("sensitivity") && File.exists(dir + "/sim/scene.json")) {
    run("Sensitivity Analysis", "scene=[" + dir + "/sim/scene.json] types=III eps_from=20 eps_to=20 eps_step=10 replicates=1 output=[" + dir + "/sens]");
    check((Table.size("Sensitivity") == 1), "Sensitivity Analysis: " + Table.size("Sensitivity") + " runs, expected 1");
} else skipped = skipped + " sensitivity";
print("suite_commands.ijm: all checks passed (" + nBeads + " beads, truth " + nTruth + ", container " + d2s(fitR, 1) + " um"
    + (skipped == "" ? "" : "; skipped, not in this build:" + skipped) + ")");
