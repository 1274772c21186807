// TomoDEM batch segmentation: every tomograph (*.tif, *.tiff) of a folder through Segment
// Beads and Fit Container, each into OUT/<name>/ (beads.csv, report.json, container.json),
// and one line per tomograph in OUT/batch.csv. A tomograph that fails stops the batch with
// its error (./tomodem macro exits 1, the folders done so far stay); to isolate failures run
// one call per file under a job scheduler. Argument: "INPUT_FOLDER OUTPUT_FOLDER [voxel_size=S]".
//   ./tomodem macro macros/batch_segment.ijm "/data/scans /data/beads"
// Resumable (issue 10, item 4): a tomograph is finished once OUT/<name>/batch_done.txt exists
// (written last, through a temporary name, with its batch.csv row and the input's size and
// date); running the batch again after a kill or a failure skips the finished ones, redoes a
// tomograph whose file changed since, and writes batch.csv anew, so no row appears twice.
// OUT/batch.log says, one line per tomograph and run, what was segmented and what skipped.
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
    done = dir + "/batch_done.txt";
    stamp = "input_bytes=" + d2s(File.length(in + "/" + name), 0) + " input_modified=" + d2s(File.lastModified(in + "/" + name), 0);
    if (File.exists(done)) {
        marker = split(File.openAsString(done), "\n");
        if (marker.length >= 2 && marker[1] == stamp && File.exists(dir + "/beads.csv") && File.exists(dir + "/container.json")) {
            lines = lines + marker[0] + "\n";
            n++;
            File.append("skipped " + name + " (finished before)", out + "/batch.log");
            print(name + ": finished before, skipped");
            continue;
        }
        deleted = File.delete(done);  // the input changed or an output is gone: redo it
    }
    File.makeDirectory(dir);
    run("Segment Beads", "tomogram=[" + in + "/" + name + "] output=[" + dir + "/beads.csv] voxel_size=[" + voxel + "]"
        + " downsample=0 threads=0 report=[" + dir + "/report.json] stages=[] more=[] refine");
    count = Table.size("Beads");
    flagged = 0;
    for (i = 0; i < count; i++) if (Table.getString("status", i, "Beads") == "flagged") flagged++;
    run("Fit Container", "beads=[" + dir + "/beads.csv] output=[" + dir + "/container.json] image=[] hole_radius=0 residuals=[]");
    row = name + "," + count + "," + flagged + "," + d2s(Table.get("radius_um", 0, "Container"), 3);
    lines = lines + row + "\n";
    n++;
    // Last, and through a temporary name: a kill before the rename leaves the tomograph unfinished.
    File.saveString(row + "\n" + stamp + "\n", done + ".partial");
    if (!File.rename(done + ".partial", done)) exit("batch_segment.ijm: cannot write " + done);
    File.append("segmented " + name, out + "/batch.log");
    print(name + ": " + count + " beads, " + flagged + " flagged");
}
if (n == 0) exit("batch_segment.ijm: no .tif in " + in);
File.saveString(lines, out + "/batch.csv.partial");
if (!File.rename(out + "/batch.csv.partial", out + "/batch.csv")) exit("batch_segment.ijm: cannot write " + out + "/batch.csv");
print("TomoDEM batch: " + n + " tomographs segmented into " + out);
