// TomoDEM batch segmentation: every tomograph (*.tif, *.tiff) of a folder through Segment
// Beads and Fit Container, each into OUT/<name>/ (beads.csv, report.json, container.json),
// and one line per tomograph in OUT/batch.csv. A tomograph that fails stops the batch with
// its error (./tomodem macro exits 1, the folders done so far stay); to isolate failures run
// one call per file under a job scheduler. Argument: "INPUT_FOLDER OUTPUT_FOLDER [voxel_size=S]".
//   ./tomodem macro macros/batch_segment.ijm "/data/scans /data/beads"
args = split(getArgument(), " ");
if (args.length < 2) exit("usage: ./tomodem macro macros/batch_segment.ijm \"INPUT_FOLDER OUTPUT_FOLDER [voxel_size=S]\"");
in = args[0]; out = args[1]; voxel = "";
for (i = 2; i < args.length; i++) {
    if (startsWith(args[i], "voxel_size=")) voxel = substring(args[i], 11);
    else exit("batch_segment.ijm: unknown argument '" + args[i] + "'");
}
if (!File.isDirectory(in)) exit("batch_segment.ijm: no such folder: " + in);
File.makeDirectory(out);
setBatchMode(true);
files = getFileList(in);
Array.sort(files);
lines = "tomogram,beads,flagged,container_radius_um\n";
n = 0;
for (f = 0; f < files.length; f++) {
    name = files[f];
    if (!(endsWith(toLowerCase(name), ".tif") || endsWith(toLowerCase(name), ".tiff"))) continue;
    if (startsWith(name, "tomogram_after")) continue;  // a phantom's after-opening state is not a run of its own
    base = substring(name, 0, lastIndexOf(name, "."));
    dir = out + "/" + base;
    File.makeDirectory(dir);
    run("Segment Beads", "tomogram=[" + in + "/" + name + "] output=[" + dir + "/beads.csv] voxel_size=[" + voxel + "]"
        + " downsample=0 threads=0 report=[" + dir + "/report.json] stages=[] more=[] refine");
    count = Table.size("Beads");
    flagged = 0;
    for (i = 0; i < count; i++) if (Table.getString("status", i, "Beads") == "flagged") flagged++;
    run("Fit Container", "beads=[" + dir + "/beads.csv] output=[" + dir + "/container.json] image=[] hole_radius=0 residuals=[]");
    lines = lines + name + "," + count + "," + flagged + "," + d2s(Table.get("radius_um", 0, "Container"), 3) + "\n";
    n++;
    print(name + ": " + count + " beads, " + flagged + " flagged");
}
if (n == 0) exit("batch_segment.ijm: no .tif in " + in);
File.saveString(lines, out + "/batch.csv");
print("TomoDEM batch: " + n + " tomographs segmented into " + out);
