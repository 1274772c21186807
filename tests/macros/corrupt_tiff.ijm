// Must fail with the native reader's one-line message: Open Tomograph on a file that
// claims to be a TIFF but is not. Argument: a folder to write it in.
out = getArgument();
setBatchMode(true);
path = out + File.separator + "corrupt.tif";
File.saveString("II*" + fromCharCode(0) + "this is not a complete TIFF file", path);
run("Open Tomograph...", "path=[" + path + "] load=auto");
print("not reached");
