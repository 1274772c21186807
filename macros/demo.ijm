// TomoDEM demo, run headless by `./tomodem demo`: the whole pipeline on a
// generated tomograph, in ImageJ with the TomoDEM plugins, every step a menu
// command as the macro recorder writes it. Writes OUT/README.txt saying what
// was done and where each file is.
// Argument: "OUT ROOT" (the output folder and the TomoDEM checkout).
args = split(getArgument(), " ");
if (args.length < 2) exit("usage: ./tomodem macro macros/demo.ijm \"OUTDIR TOMODEM_ROOT\"");
out = args[0];
root = args[1];
File.makeDirectory(File.getParent(out));
File.makeDirectory(out);
if (!File.isDirectory(out)) exit("demo.ijm: cannot create " + out);
setBatchMode(true);
done = "";
t0 = getTime();

// 1. The plugins and their native core.
about = call("org.tomodem.ij.AboutTomoDEM.text");
File.saveString(about + "\n", out + "/versions.txt");
done = done + "versions.txt             TomoDEM " + call("org.tomodem.ij.AboutTomoDEM.version") + " and its native libraries\n";

// 2. The recorded pipeline (macros/pipeline.ijm): Generate Phantom (with the
//    packing after the hole was opened) -> Segment Beads -> Fit Container ->
//    Simulate DEM -> Compare Configurations with the tomograph after opening.
pipe = out + "/pipeline";
runMacro(root + "/macros/pipeline.ijm", pipe + " preset=small seed=1 hole=container");
done = done + "pipeline/                the recorded pipeline (macros/pipeline.ijm); pipeline/pipeline.txt sums it up\n"
    + "  tomogram.tif, truth.csv   a synthetic tomograph (300 beads, the paper's artifacts) and its ground truth\n"
    + "  beads.csv, report.json    the beads Segment Beads found, and its report (estimates, timings, memory)\n"
    + "  container.json           the container fitted to the beads\n"
    + "  sim/                     the hourglass simulation: final.csv, summary.json, energy.csv, VTK snapshots\n"
    + "  compare.json             the simulated end state against the tomograph after opening (truth_after.csv)\n";

// 3. How good the detection is: the found beads against the ground truth.
run("Compare Configurations", "reference=[" + pipe + "/truth.csv] other=[" + pipe + "/beads.csv] pair=position json=[" + out + "/detection_vs_truth.json] pairs=[" + out + "/detection_pairs.csv]");
matched = Table.get("matched", 0, "Compare");
meanDisp = Table.get("mean_displacement_um", 0, "Compare");
nTruth = 0;
lines = split(File.openAsString(pipe + "/truth.csv"), "\n");
nTruth = lines.length - 1;
done = done + "detection_vs_truth.json  segmentation against the truth: " + matched + " of " + nTruth
    + " beads matched, mean centre error " + d2s(meanDisp, 2) + " um\n";

// 4. The microstructure of the found packing.
run("Microstructure", "plots beads=[" + pipe + "/beads.csv] container=[" + pipe + "/container.json] output=[" + out + "/microstructure]");
phi = Table.get("core_packing_fraction", 0, "Microstructure");
z = Table.get("core_mean_coordination", 0, "Microstructure");
done = done + "microstructure/          radius histogram, packing fraction profiles, coordination: packing fraction "
    + d2s(phi, 3) + ", mean coordination " + d2s(z, 2) + "\n";

summary = File.openAsString(pipe + "/pipeline.txt");
text = "TomoDEM demo: what was done, and the files in " + out + "\n"
    + "(" + d2s((getTime() - t0) / 1000, 1) + " s)\n\n" + summary + "\n" + done;
File.saveString(text, out + "/README.txt");
print(text);
