// TomoDEM demo, run headless by `./tomodem demo` (through ./tomodem macro):
// does what the pipeline can do so far, in ImageJ with the TomoDEM plugins,
// and writes out/demo/README.txt saying what it did and where each file is.
// Argument: the output folder. Later issues add their steps below.
out = getArgument();
if (out == "") exit("usage: ./tomodem macro macros/demo.ijm OUTDIR");
File.makeDirectory(out);
setBatchMode(true);
done = "";

// 1. The plugins and their native core.
about = call("org.tomodem.ij.AboutTomoDEM.text");
File.saveString(about + "\n", out + "/versions.txt");
done = done + "versions.txt      TomoDEM " + call("org.tomodem.ij.AboutTomoDEM.version")
     + ", the native libraries it was built with, where the JNI library came from\n";

// 2. A tomograph: a synthetic one from the CLI's phantom generator when it is
//    built (build/bin/tomodem next to build/imagej/plugins).
cli = File.getParent(File.getParent(getDirectory("plugins"))) + File.separator + "bin" + File.separator + "tomodem";
tomogram = out + "/phantom/tomogram.tif";
if (File.exists(cli) && indexOf(exec(cli, "--help"), "phantom") >= 0) {
    cliOutput = exec(cli, "phantom", "--preset", "small", "--seed", "1", "--out", out + "/phantom");
    if (!File.exists(tomogram)) exit("tomodem phantom wrote no " + tomogram + ":\n" + cliOutput);
    done = done + "phantom/          a synthetic tomograph with its ground truth (tomodem phantom)\n";
}

// 3. Open it as a calibrated stack through the native TIFF reader.
if (File.exists(tomogram)) {
    run("Open Tomograph...", "path=[" + tomogram + "] load=auto");
    getVoxelSize(sx, sy, sz, unit);
    line = getTitle() + ": " + getWidth() + " x " + getHeight() + " x " + nSlices + ", "
         + bitDepth() + "-bit, voxel " + sx + " x " + sy + " x " + sz + " " + unit;
    if (is("Virtual Stack")) line = line + " (virtual stack)";
    File.saveString(line + "\n", out + "/tomogram_info.txt");
    done = done + "tomogram_info.txt the tomograph as Open Tomograph sees it: " + line + "\n";
    close();
} else {
    done = done + "(no tomograph yet: the phantom generator is not built)\n";
}

File.saveString("TomoDEM demo: what was done, and the files in " + out + "\n\n" + done, out + "/README.txt");
print("TomoDEM demo wrote " + out + ":");
print(done);
