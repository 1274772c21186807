// An Edit Beads action on an id the list does not hold is a macro error naming the id, and
// the list file is left as it was. Argument: a work folder.
out = getArgument();
setBatchMode(true);
File.makeDirectory(out);
csv = out + "/bad_id.csv";
File.saveString("id,x_um,y_um,z_um,r_um,status\n1,10,10,10,5,auto\n", csv);
run("Edit Beads", "beads=[" + csv + "] action=delete id=812");
print("not reached");
