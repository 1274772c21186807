// macros/batch_segment.ijm over a folder of two generated tomographs (issue 8, item 4): each
// gets its folder with beads.csv, report.json and container.json, and batch.csv one line
// each whose bead count is that of its beads.csv and at least half the phantom's truth
// (detection accuracy is tested natively; this tests the batch).
// Argument: "WORK_FOLDER SOURCE_FOLDER" (the repository, for macros/).
a = split(getArgument(), " ");
if (a.length != 2) exit("usage: suite_batch.ijm \"WORK SOURCE\"");
work = a[0] + "/batch";
setBatchMode(true);
File.makeDirectory(a[0]);
File.makeDirectory(work);
in = work + "/in";
File.makeDirectory(in);
truth = newArray(2);
for (s = 1; s <= 2; s++) {
    ph = work + "/phantom" + s;
    run("Generate Phantom", "preset=tiny seed=" + s + " output=[" + ph + "] voxel_size=0");
    truth[s - 1] = Table.size("Beads");
    close("*");
    if (File.exists(in + "/scan" + s + ".tif")) deleted = File.delete(in + "/scan" + s + ".tif");
    if (!File.rename(ph + "/tomogram.tif", in + "/scan" + s + ".tif")) exit("cannot move the phantom's tomogram");
}
runMacro(a[1] + "/macros/batch_segment.ijm", in + " " + work + "/out");
rows = split(File.openAsString(work + "/out/batch.csv"), "\n");
if (rows.length != 3) exit("batch.csv has " + (rows.length - 1) + " rows, expected 2");
for (s = 1; s <= 2; s++) {
    f = split(rows[s], ",");
    if (f[0] != "scan" + s + ".tif") exit("batch.csv row " + s + " is " + rows[s]);
    n = parseInt(f[1]);
    if (n < 0.5 * truth[s - 1]) exit("scan" + s + ": " + n + " beads, truth " + truth[s - 1]);
    listed = split(File.openAsString(work + "/out/scan" + s + "/beads.csv"), "\n");
    if (listed.length - 1 != n) exit("scan" + s + ": batch.csv says " + n + " beads, its beads.csv has " + (listed.length - 1));
    for (k = 0; k < 3; k++) {
        file = newArray("beads.csv", "report.json", "container.json");
        if (!File.exists(work + "/out/scan" + s + "/" + file[k])) exit("no " + file[k] + " for scan" + s);
    }
}
print("suite_batch.ijm: all checks passed (" + rows[1] + " | " + rows[2] + ")");
