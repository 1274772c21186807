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
function has(cmd) { if (call("org.tomodem.ij.MacroFunctions.hasCommand", cmd) == "1") return true; return false; }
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
for (i = 0; i < labels.length; i++) check((List.get(labels[i]) != ""), "" + labels[i] + " is not in the menus");

// Generate Phantom: tomograph + truth, the truth as the table "Beads".
ph = dir + "/phantom";
run("Generate Phantom", "preset=tiny seed=3 output=[" + ph + "] voxel_size=0 open");
nTruth = Table.size("Beads");
meanR = 0;
for (i = 0; i < nTruth; i++) meanR += Table.get("r_um", i, "Beads") / nTruth;
check((nTruth >= 10), "the tiny phantom has " + nTruth + " beads");
check((File.exists(ph + "/tomogram.tif") && File.exists(ph + "/container.json")), "Generate Phantom wrote no tomogram/container");
check((nImages == 1 && nSlices > 10), "Generate Phantom did not open the tomograph");
getVoxelSize(sx, sy, sz, unit);
check((sx > 0 && sx == sy && sx == sz && (unit == "micron" || unit == "microns")), "phantom voxel " + sx + " x " + sz + " " + unit);
close("*");

// Segment Beads: the table "Beads" is the CSV the command wrote, row for row; on this tiny
// phantom (radius ~6 voxels) the count is within 25 % of the truth's and 75 % of the truth is
// matched (Compare Configurations, pairing by position). Detection accuracy proper is tested
// natively (tests/native/spheres) and benchmarked on the medium phantom.
tomogram = ph + "/tomogram.tif";
run("Segment Beads", "tomogram=[" + tomogram + "] output=[" + dir + "/beads.csv] voxel_size=[] downsample=0 threads=0 report=[" + dir + "/report.json] stages=[" + dir + "/stages] more=[] refine open");
nBeads = Table.size("Beads");
rows = split(File.openAsString(dir + "/beads.csv"), "\n");
check((rows.length - 1 == nBeads), "the Beads table has " + nBeads + " rows, beads.csv " + (rows.length - 1));
first = split(rows[1], ",");
check((parseFloat(first[4]) == Table.get("r_um", 0, "Beads") && first[0] == d2s(Table.get("id", 0, "Beads"), 0)), "Beads row 0 differs from beads.csv: " + rows[1]);
check((abs(nBeads - nTruth) <= 0.25 * nTruth), "Segment Beads found " + nBeads + " beads, the truth has " + nTruth);
check((Overlay.size > nBeads), "no bead overlay on the tomograph (" + Overlay.size + " elements)");
check((File.exists(dir + "/stages/labels.tif") && File.exists(dir + "/report.json")), "no stages or report");
close("*");
run("Compare Configurations", "reference=[" + ph + "/truth.csv] other=[" + dir + "/beads.csv] pair=position json=[" + dir + "/compare.json] pairs=[" + dir + "/pairs.csv]");
matched = Table.get("matched", 0, "Compare");
check((matched >= 0.75 * nTruth), "only " + matched + " of " + nTruth + " truth beads matched");
check((Table.size("Pairs") == matched), "the Pairs table has " + Table.size("Pairs") + " rows, matched " + matched);
truthR = jsonNumber(ph + "/container.json", "radius_um");

// Fit Container on the phantom's true beads: the inner radius within 0.5 % of the phantom's
// (the fit from segmented beads is as good as the segmentation; tests/native/container).
run("Fit Container", "beads=[" + ph + "/truth.csv] output=[" + dir + "/container.json] image=[] hole_radius=0 residuals=[]");
fitR = Table.get("radius_um", 0, "Container");
check((abs(fitR - truthR) <= 0.005 * truthR), "fitted radius " + fitR + " um, the phantom's " + truthR);

// The stages one at a time, each image opened calibrated.
close("*");
run("Preprocess", "tomogram=[" + tomogram + "] output=[" + dir + "/binary.tif] voxel_size=[] report=[] more=[] open");
check((bitDepth() == 8 && nSlices > 10), "Preprocess opened a " + bitDepth() + "-bit image of " + nSlices + " slices (" + getTitle() + ")");
getVoxelSize(bx, by, bz, unit);
check((bx == sx && bz == sz), "binary voxel " + bx + " x " + bz + ", the tomograph's " + sx);
run("Distance Map...", "binary=[" + dir + "/binary.tif] output=[" + dir + "/distance.tif] voxel_size=[] open");
check((bitDepth() == 32), "Distance Map opened a " + bitDepth() + "-bit image");
Stack.getStatistics(voxels, mean, min, max);
check((max > 0.5 * meanR && max < 1.5 * meanR), "largest distance " + max + " um for beads of mean radius " + meanR + " um");
run("Watershed 3D", "distance=[" + dir + "/distance.tif] output=[" + dir + "/labels.tif] h_um=0 bead_radius=0 voxel_size=[] open");
Stack.getStatistics(voxels, mean, min, max);
check((max >= 0.5 * nTruth && max <= 2 * nTruth), "watershed labels up to " + max + ", truth " + nTruth);
nLabels = max;
run("Fit Spheres", "labels=[" + dir + "/labels.tif] output=[" + dir + "/fit.csv] distance=[" + dir + "/distance.tif] gray=[] h_um=0 container=[] voxel_size=[]");
// One bead per region, give or take the merges and splits it reports.
check((Table.size("Beads") >= 0.5 * nLabels && Table.size("Beads") <= 1.5 * nLabels), "Fit Spheres found " + Table.size("Beads") + " beads in " + nLabels + " regions");
close("*");

if (has("merge-spheres")) {
    run("Merge Over-segmentation", "labels=[" + dir + "/labels.tif] beads=[" + dir + "/fit.csv] output=[" + dir + "/merged.csv] distance=[]");
    check((Table.size("Beads") > 0), "Merge Over-segmentation left no beads");
} else skipped = skipped + " merge-spheres";
if (has("refine")) {
    run("Optimize Spheres", "beads=[" + dir + "/fit.csv] gray=[" + tomogram + "] output=[" + dir + "/refined.csv] container=[] voxel_size=[]");
    check((Table.size("Beads") > 0), "Optimize Spheres left no beads");
} else skipped = skipped + " refine";

// Simulate DEM from beads + container with a Table II preset.
if (has("scene") && has("simulate")) {
    run("Simulate DEM", "scene=[] beads=[" + ph + "/truth.csv] container=[" + dir + "/container.json] preset=S4_5 keep_hole seed=1 output=[" + dir + "/sim] threads=0");
    check((File.exists(dir + "/sim/final.csv") && File.exists(dir + "/sim/scene.json")), "Simulate DEM wrote no scene.json or final.csv");
    check((Table.size("Final beads") > 0.5 * nTruth && Table.size("Final beads") + Table.get("discharged", 0, "Simulation") == nTruth), "Final beads " + Table.size("Final beads") + " + discharged " + Table.get("discharged", 0, "Simulation") + " is not the " + nTruth + " beads simulated");
    steps = Table.get("steps", 0, "Simulation");
    check((steps >= 29990 && steps <= 30010), "the simulation ran " + steps + " steps, the protocol is 0.3 s / 10 us");
    run("Compare Configurations", "reference=[" + ph + "/truth.csv] other=[" + dir + "/sim/final.csv] pair=id json=[" + dir + "/sim_compare.json] pairs=[]");
    check((Table.get("matched", 0, "Compare") == Table.size("Final beads")), "pair=id did not match every simulated bead");
} else skipped = skipped + " scene/simulate";

if (has("microstructure")) {
    run("Microstructure", "beads=[" + dir + "/beads.csv] container=[" + dir + "/container.json] output=[" + dir + "/micro] plots");
    check((File.exists(dir + "/micro/summary.json")), "Microstructure wrote no summary.json");
} else skipped = skipped + " microstructure";
if (has("render")) {
    run("Render Beads", "beads=[" + dir + "/beads.csv] output=[" + dir + "/render.tif] like=[" + tomogram + "] voxel_size=[] container=[] open");
    check((getWidth() > 0 && nSlices > 10), "Render Beads opened no stack");
    close("*");
} else skipped = skipped + " render";
if (has("export-liggghts") && File.exists(dir + "/sim/scene.json")) {
    run("Export to LIGGGHTS", "scene=[" + dir + "/sim/scene.json] output=[" + dir + "/liggghts]");
    written = getFileList(dir + "/liggghts");
    check((written.length > 0), "Export to LIGGGHTS wrote nothing");
} else skipped = skipped + " export-liggghts";
if (has("sensitivity") && File.exists(dir + "/sim/scene.json")) {
    run("Sensitivity Analysis", "scene=[" + dir + "/sim/scene.json] types=III eps_from=20 eps_to=20 eps_step=10 replicates=1 output=[" + dir + "/sens]");
    check((Table.size("Sensitivity") == 1), "Sensitivity Analysis: " + Table.size("Sensitivity") + " runs, expected 1");
} else skipped = skipped + " sensitivity";
note = "";
if (skipped != "") note = "; skipped, not in this build:" + skipped;
print("suite_commands.ijm: all checks passed (" + nBeads + " beads, truth " + nTruth + ", container " + d2s(fitR, 1) + " um" + note + ")");
