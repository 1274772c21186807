package org.tomodem.core;

import java.io.File;
import java.nio.file.Files;
import java.nio.file.Path;
import java.nio.file.Paths;
import java.util.ArrayList;
import java.util.Collections;
import java.util.List;

/**
 * The argument list of one native command, checked word by word before any native call: input
 * files must exist, output folders are created, numbers must be finite and in range. Each check
 * names the command, the option and the value, so a bad dialog entry or macro option gives one
 * clear IllegalArgumentException. Optional numbers use NaN for "not set" (the core estimates
 * them), optional strings null or "".
 *
 * <pre>
 *   ArgList.of("fit-container").input("beads", beads).out(json).positiveIfSet("--hole-radius-um", h).run(p);
 * </pre>
 */
public final class ArgList {
    private final String command;
    private final List<String> words = new ArrayList<String>();

    private ArgList(String command) {
        this.command = command;
    }

    public static ArgList of(String command) {
        return new ArgList(command);
    }

    public String command() {
        return command;
    }

    /** The words after the command name, as the CLI would get them. */
    public List<String> words() {
        return Collections.unmodifiableList(words);
    }

    /** A positional input file (or folder) that must exist. */
    public ArgList input(String what, String path) {
        words.add(existing(what, path));
        return this;
    }

    /** A positional word taken as it is (a preset name, a type list). */
    public ArgList word(String what, String value) {
        if (value == null || value.trim().isEmpty()) throw bad(what, value, "is empty");
        words.add(value.trim());
        return this;
    }

    /** --out FILE; the parent folder is created. */
    public ArgList out(String path) {
        return output("--out", path, false);
    }

    /** --out DIR; the folder is created. */
    public ArgList outDir(String path) {
        return output("--out", path, true);
    }

    /** An output file option (key FILE) if path is set; its parent folder is created. */
    public ArgList outputIfSet(String key, String path) {
        if (isSet(path)) output(key, path, false);
        return this;
    }

    /** An output folder option (key DIR) if path is set. */
    public ArgList outputDirIfSet(String key, String path) {
        if (isSet(path)) output(key, path, true);
        return this;
    }

    /** An input file option (key FILE) if path is set; the file must exist. */
    public ArgList inputIfSet(String key, String path) {
        if (isSet(path)) {
            words.add(key);
            words.add(existing(key, path));
        }
        return this;
    }

    /** key VALUE if value is set (a choice or a free word). */
    public ArgList optionIfSet(String key, String value) {
        if (isSet(value)) {
            words.add(key);
            words.add(value.trim());
        }
        return this;
    }

    /** key VALUE, value one of allowed. */
    public ArgList choice(String key, String value, String... allowed) {
        for (String a : allowed) {
            if (a.equals(value)) {
                words.add(key);
                words.add(value);
                return this;
            }
        }
        throw bad(key, value, "is not one of " + String.join(", ", allowed));
    }

    /** key V with V finite and > 0, if V is not NaN. */
    public ArgList positiveIfSet(String key, double value) {
        if (Double.isNaN(value)) return this;
        if (Double.isInfinite(value) || value <= 0) throw bad(key, String.valueOf(value), "must be a finite number > 0");
        words.add(key);
        words.add(number(value));
        return this;
    }

    /** key V with V finite and >= 0, if V is not NaN. */
    public ArgList nonNegativeIfSet(String key, double value) {
        if (Double.isNaN(value)) return this;
        if (Double.isInfinite(value) || value < 0) throw bad(key, String.valueOf(value), "must be a finite number >= 0");
        words.add(key);
        words.add(number(value));
        return this;
    }

    /** key N with N >= min. */
    public ArgList integer(String key, long value, long min) {
        if (value < min) throw bad(key, String.valueOf(value), "must be an integer >= " + min);
        words.add(key);
        words.add(String.valueOf(value));
        return this;
    }

    /** key N if N >= min; a value below min means "not set". */
    public ArgList integerIfAtLeast(String key, long value, long min) {
        if (value >= min) integer(key, value, min);
        return this;
    }

    /** A voxel size option ("S" or "SX,SY,SZ"), each part finite and > 0, if set. */
    public ArgList voxelIfSet(String key, String value) {
        if (!isSet(value)) return this;
        String[] parts = value.trim().split(",");
        if (parts.length != 1 && parts.length != 3) throw bad(key, value, "must be S or SX,SY,SZ");
        for (String p : parts) {
            double v;
            try {
                v = Double.parseDouble(p.trim());
            } catch (NumberFormatException e) {
                throw bad(key, value, "is not a number");
            }
            if (Double.isNaN(v) || Double.isInfinite(v) || v <= 0) throw bad(key, value, "must be > 0");
        }
        words.add(key);
        words.add(value.trim().replace(" ", ""));
        return this;
    }

    /** A flag (no value) if on. */
    public ArgList flag(String key, boolean on) {
        if (on) words.add(key);
        return this;
    }

    /** Extra words as a person would type them after the command ("--sigma-um 3 --no-wall"). */
    public ArgList extra(String text) {
        if (!isSet(text)) return this;
        for (String w : text.trim().split("\\s+")) words.add(w);
        return this;
    }

    /** Runs the command in-process (see {@link Commands#run}). */
    public void run(ProgressListener listener) {
        Commands.run(command, words, listener);
    }

    @Override
    public String toString() {
        return command + " " + String.join(" ", words);
    }

    static boolean isSet(String s) {
        return s != null && !s.trim().isEmpty();
    }

    /** A number as the CLI parses it: shortest round-trip decimal, no locale. */
    static String number(double v) {
        if (v == Math.rint(v) && Math.abs(v) < 1e15) return String.valueOf((long) v);
        return Double.toString(v);
    }

    private String existing(String what, String path) {
        if (!isSet(path)) throw bad(what, path, "no file given");
        File f = new File(path.trim());
        if (!f.exists()) throw new IllegalArgumentException(command + ": " + what + ": no such file: " + path);
        if (!f.canRead()) throw new IllegalArgumentException(command + ": " + what + ": cannot read " + path);
        return f.getPath();
    }

    private ArgList output(String key, String path, boolean folder) {
        if (!isSet(path)) throw bad(key, path, "no file given");
        Path p = Paths.get(path.trim()).toAbsolutePath();
        Path dir = folder ? p : p.getParent();
        try {
            if (dir != null) Files.createDirectories(dir);
        } catch (java.io.IOException | RuntimeException e) {
            throw new IllegalArgumentException(command + ": " + key + ": cannot create folder " + dir + " ("
                    + e.getMessage() + ")");
        }
        if (!folder && Files.isDirectory(p)) throw bad(key, path, "is a folder, not a file");
        words.add(key);
        words.add(path.trim());
        return this;
    }

    private IllegalArgumentException bad(String what, String value, String why) {
        return new IllegalArgumentException(command + ": " + what + " '" + (value == null ? "" : value) + "' " + why);
    }
}
