// Edit Beads' native actions as macro commands (issue 8, item 3): split, refit, through the
// native split and refine on the tomograph's block around the bead. A tiny phantom is
// segmented; two touching beads are merged into one (what an under-segmentation gives: one
// sphere of their volume at their volume-weighted centre) and flagged; action=split k=2 must
// give back the two beads, each within half a voxel of its ground-truth centre and radius;
// undo and redo; then a bead moved by 1.5 voxels comes back to its fit with action=refit.
// Argument: a work folder.
out = getArgument();
if (out == "") exit("usage: suite_split.ijm OUTDIR");
setBatchMode(true);
dir = out + "/split";
File.makeDirectory(out);
File.makeDirectory(dir);
ph = dir + "/phantom";
tomogram = ph + "/tomogram.tif";
csv = dir + "/beads.csv";
journal = dir + "/beads.edits.jsonl";
if (File.exists(journal)) deleted = File.delete(journal);
function check(ok, what) { if (!ok) exit("suite_split.ijm: " + what); }
function edit(options) { run("Edit Beads", "beads=[" + csv + "] " + options); }
function row(id) {
    for (i = 0; i < Table.size("Beads"); i++) if (Table.get("id", i, "Beads") == id) return i;
    return -1;
}
function dist(ax, ay, az, bx, by, bz) { return sqrt((ax - bx) * (ax - bx) + (ay - by) * (ay - by) + (az - bz) * (az - bz)); }

run("Generate Phantom", "preset=tiny seed=3 output=[" + ph + "] voxel_size=0 open");
getVoxelSize(vox, vy, vz, unit);
close("*");
// Ground truth, from the phantom's truth.csv.
rows = split(File.openAsString(ph + "/truth.csv"), "\n");
head = split(rows[0], ",");
nT = rows.length - 1;
tx = newArray(nT); ty = newArray(nT); tz = newArray(nT); tr = newArray(nT);
for (i = 0; i < nT; i++) {
    f = split(rows[i + 1], ",");
    tx[i] = parseFloat(f[1]); ty[i] = parseFloat(f[2]); tz[i] = parseFloat(f[3]); tr[i] = parseFloat(f[4]);
}
function nearestTruth(x, y, z) {
    best = -1; bd = 1e30;
    for (t = 0; t < nT; t++) { d = dist(x, y, z, tx[t], ty[t], tz[t]); if (d < bd) { bd = d; best = t; } }
    return best;
}

run("Segment Beads", "tomogram=[" + tomogram + "] output=[" + csv + "] voxel_size=[] downsample=0 threads=0 report=[] stages=[] more=[] refine");
n0 = Table.size("Beads");
check((n0 > 0.8 * nT), "Segment Beads found " + n0 + " of " + nT + " beads");
// Two auto beads in contact, both well inside the image and well fitted.
a = -1; b = -1;
for (i = 0; i < n0 && a < 0; i++) {
    if (Table.getString("status", i, "Beads") != "auto") continue;
    for (j = i + 1; j < n0 && a < 0; j++) {
        if (Table.getString("status", j, "Beads") != "auto") continue;
        d = dist(Table.get("x_um", i, "Beads"), Table.get("y_um", i, "Beads"), Table.get("z_um", i, "Beads"),
                 Table.get("x_um", j, "Beads"), Table.get("y_um", j, "Beads"), Table.get("z_um", j, "Beads"));
        if (d < 1.02 * (Table.get("r_um", i, "Beads") + Table.get("r_um", j, "Beads"))) {
            a = Table.get("id", i, "Beads"); b = Table.get("id", j, "Beads");
        }
    }
}
check((a > 0), "no two auto beads in contact in the tiny phantom");
ta = nearestTruth(Table.get("x_um", row(a), "Beads"), Table.get("y_um", row(a), "Beads"), Table.get("z_um", row(a), "Beads"));
tb = nearestTruth(Table.get("x_um", row(b), "Beads"), Table.get("y_um", row(b), "Beads"), Table.get("z_um", row(b), "Beads"));
check((ta != tb), "beads " + a + " and " + b + " have the same true bead");

// The under-segmentation: one flagged sphere of the two beads' volume.
edit("action=merge id=" + a + " id2=" + b);
edit("action=status id=" + a + " status=flagged");
check((Table.size("Beads") == n0 - 1), "merge left " + Table.size("Beads") + " beads");
edit("action=split id=" + a + " k=2 image=[" + tomogram + "] container=[" + ph + "/container.json]");
check((Table.size("Beads") == n0), "split gave " + Table.size("Beads") + " beads, expected " + n0);
ids = newArray(a, -1);
maxId = 0;
for (i = 0; i < Table.size("Beads"); i++) maxId = maxOf(maxId, Table.get("id", i, "Beads"));
ids[1] = maxId;  // the second part takes the next free id, the largest now
for (p = 0; p < 2; p++) {
    r = row(ids[p]);
    check((r >= 0 && Table.getString("status", r, "Beads") == "split"), "part " + ids[p] + " missing or not split");
    x = Table.get("x_um", r, "Beads"); y = Table.get("y_um", r, "Beads"); z = Table.get("z_um", r, "Beads");
    t = nearestTruth(x, y, z);
    check((t == ta || t == tb), "part " + ids[p] + " lies nearest to true bead " + t + ", not to " + ta + " or " + tb);
    e = dist(x, y, z, tx[t], ty[t], tz[t]) / vox;
    er = abs(Table.get("r_um", r, "Beads") - tr[t]) / vox;
    print("suite_split.ijm: part " + ids[p] + ": centre error " + d2s(e, 3) + " voxel, radius error " + d2s(er, 3) + " voxel");
    check((e < 0.5 && er < 0.5), "part " + ids[p] + " is " + e + " voxel from its true centre, radius off by " + er + " voxel");
}
t0 = nearestTruth(Table.get("x_um", row(ids[0]), "Beads"), Table.get("y_um", row(ids[0]), "Beads"), Table.get("z_um", row(ids[0]), "Beads"));
t1 = nearestTruth(Table.get("x_um", row(ids[1]), "Beads"), Table.get("y_um", row(ids[1]), "Beads"), Table.get("z_um", row(ids[1]), "Beads"));
check((t0 != t1), "both parts are the same true bead");
edit("action=undo");
check((Table.size("Beads") == n0 - 1 && Table.getString("status", row(a), "Beads") == "flagged"), "undo did not bring the fused bead back");
edit("action=redo");
check((Table.size("Beads") == n0 && row(ids[1]) >= 0), "redo did not split again");

// Re-fit: an auto bead moved 1.5 voxels in x comes back to the tomograph's fit.
c = -1;
for (i = 0; i < Table.size("Beads") && c < 0; i++) {
    if (Table.getString("status", i, "Beads") == "auto" && Table.get("id", i, "Beads") != ids[0]) c = Table.get("id", i, "Beads");
}
check((c > 0), "no auto bead left to re-fit");
cx = Table.get("x_um", row(c), "Beads"); cy = Table.get("y_um", row(c), "Beads"); cz = Table.get("z_um", row(c), "Beads");
edit("action=move id=" + c + " x=" + (cx + 1.5 * vox) + " y=" + cy + " z=" + cz);
edit("action=refit id=" + c + " image=[" + tomogram + "] container=[" + ph + "/container.json]");
e = dist(Table.get("x_um", row(c), "Beads"), Table.get("y_um", row(c), "Beads"), Table.get("z_um", row(c), "Beads"), cx, cy, cz) / vox;
print("suite_split.ijm: refit of bead " + c + " after a 1.5-voxel move: " + d2s(e, 3) + " voxel from its fit");
check((e < 0.2), "refit left bead " + c + " " + e + " voxel from its fit");
check((Table.getString("status", row(c), "Beads") == "manual"), "refit changed the status of the moved (manual) bead");

edit("action=save");
saved = split(File.openAsString(csv), "\n");
check((saved.length - 1 == n0), "saved " + (saved.length - 1) + " beads, expected " + n0);
nsplit = 0;
for (i = 1; i < saved.length; i++) if (indexOf(saved[i], ",split") > 0) nsplit++;
check((nsplit >= 2), "the saved list holds " + nsplit + " split beads");
j = split(File.openAsString(journal), "\n");
check((indexOf(j[2], "\"action\":\"split\"") > 0), "journal line 3 is not the split: " + j[2]);
edit("action=close");
print("suite_split.ijm: all checks passed");
