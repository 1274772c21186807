// Edit Beads as macro commands (issue 8, items 3 and 5): every action on a hand-written list
// of five beads, checked against values known by hand; undo/redo; the atomic save; the journal
// after every edit; and restoring unsaved edits from the journal after the session is dropped.
// Argument: a work folder.
out = getArgument();
if (out == "") exit("usage: suite_edit.ijm OUTDIR");
setBatchMode(true);
dir = out + "/edit";
File.makeDirectory(out);
File.makeDirectory(dir);
csv = dir + "/beads.csv";
journal = dir + "/beads.edits.jsonl";
if (File.exists(journal)) deleted = File.delete(journal);
File.saveString("id,x_um,y_um,z_um,r_um,status,flag_reason\n"
    + "1,100,100,100,10,auto,\n2,130,100,100,10,flagged,under_segmented\n3,100,140,100,20,auto,\n"
    + "7,200,200,50,12.5,flagged,bad_cut\n9,50,50,150,8,merged,\n", csv);
function edit(options) { run("Edit Beads", "beads=[" + csv + "] " + options); }
function row(id) {
    for (i = 0; i < Table.size("Beads"); i++) if (Table.get("id", i, "Beads") == id) return i;
    return -1;
}
function check(ok, what) { if (!ok) exit("suite_edit.ijm: " + what); }
function lines(path) { return split(File.openAsString(path), "\n"); }

edit("action=open");
check((Table.size("Beads") == 5), "open: " + Table.size("Beads") + " beads, not 5");
edit("action=delete id=3");
check((Table.size("Beads") == 4 && row(3) < 0), "delete id=3 left " + Table.size("Beads") + " beads");
edit("action=undo");
check((Table.size("Beads") == 5 && row(3) == 2), "undo did not put bead 3 back at row 2");
edit("action=redo");
check((row(3) < 0), "redo did not delete bead 3 again");
edit("action=merge id=1 id2=2");
r = Table.get("r_um", row(1), "Beads");
check((abs(r - pow(2000, 1 / 3)) < 1e-3), "merged radius " + r + ", expected cbrt(10^3 + 10^3) = 12.599");
check((abs(Table.get("x_um", row(1), "Beads") - 115) < 1e-9), "merged x not the volume-weighted 115");
check((Table.getString("status", row(1), "Beads") == "merged" && row(2) < 0), "merge left bead 2 or the wrong status");
edit("action=add x=300 y=310 z=60 r=11");
check((row(10) == Table.size("Beads") - 1), "add did not append bead 10");
check((Table.getString("status", row(10), "Beads") == "manual"), "an added bead is not manual");
edit("action=move id=7 x=201.5 y=199 z=52");
check((Table.get("z_um", row(7), "Beads") == 52 && Table.getString("status", row(7), "Beads") == "manual"), "move id=7");
edit("action=resize id=9 r=8.5");
check((Table.get("r_um", row(9), "Beads") == 8.5), "resize id=9");
edit("action=status id=10 status=flagged");
check((Table.getString("status", row(10), "Beads") == "flagged"), "status id=10");
check((call("org.tomodem.ij.EditBeads.flagged", csv) == "1"), "flagged count " + call("org.tomodem.ij.EditBeads.flagged", csv));
edit("action=save");

saved = lines(csv);
check((saved[0] == "id,x_um,y_um,z_um,r_um,status,flag_reason"), "saved header " + saved[0]);
check((saved.length == 5), "saved " + (saved.length - 1) + " beads, expected 4");
check((startsWith(saved[1], "1,115,100,100,12.599210498948") && endsWith(saved[1], ",merged,")), "saved row 1: " + saved[1]);
check((saved[2] == "7,201.5,199,52,12.5,manual,"), "saved row 2: " + saved[2]);
check((saved[4] == "10,300,310,60,11,flagged,"), "saved row 4: " + saved[4]);
files = getFileList(dir);
check((files.length == 2), "the folder holds " + files.length + " files (a temporary file left?)");
j = lines(journal);
// delete, undo, redo, merge, add, move, resize, status, saved
check((j.length == 9), "journal has " + j.length + " lines, expected 9");
check((indexOf(j[0], "\"action\":\"delete\"") > 0 && indexOf(j[8], "\"action\":\"saved\"") > 0), "journal lines: " + j[0]);

// Unsaved edits survive the session: drop it, restore from the journal.
edit("action=delete id=9");
edit("action=resize id=1 r=12");
edit("action=close");
edit("action=restore");
check((row(9) < 0 && Table.get("r_um", row(1), "Beads") == 12), "restore did not bring back the unsaved edits");
check((lengthOf(File.openAsString(csv)) > 0 && indexOf(File.openAsString(csv), "\n9,") > 0), "restore changed the saved file");
edit("action=save");
check((indexOf(File.openAsString(csv), "\n9,") < 0), "the restored edits were not saved");
edit("action=close");
print("suite_edit.ijm: all checks passed");
