// A bead list with a non-positive radius is refused by Fit Container with the core's message
// naming the file and line (a macro error in batch mode). Argument: a work folder.
out = getArgument();
setBatchMode(true);
File.makeDirectory(out);
csv = out + "/bad_radius.csv";
File.saveString("id,x_um,y_um,z_um,r_um,status\n1,10,10,10,5,auto\n2,30,10,10,-1,auto\n", csv);
run("Fit Container", "beads=[" + csv + "] output=[" + out + "/never.json] image=[] hole_radius=0 residuals=[]");
print("not reached");
