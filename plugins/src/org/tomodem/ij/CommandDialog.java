package org.tomodem.ij;

import ij.Macro;
import ij.Prefs;
import ij.gui.GenericDialog;

import java.util.ArrayList;
import java.util.LinkedHashMap;
import java.util.List;
import java.util.Map;

/**
 * The dialog of a TomoDEM command: a GenericDialog whose every label starts with a unique word
 * (the macro key: "Beads CSV" is {@code beads=}), so the recorder records the call and a macro
 * replays it with no dialog, also in batch mode. A checkbox comes first or right after a
 * number or a choice, never right after a text field: the recorder writes an empty field as
 * {@code key= } and ImageJ then reads a checkbox key that follows as that field's value. Values are remembered between calls in
 * IJ_Prefs ({@code tomodem.<command>.<key>}) after a run from the menu that succeeded; a macro
 * call neither reads nor changes them (it gets the documented defaults for keys it leaves out).
 */
final class CommandDialog {
    private enum Kind { FILE, FOLDER, TEXT, NUMBER, INTEGER, CHECK, CHOICE }

    private static final class Field {
        final Kind kind;
        final String key;
        final String fallback;

        Field(Kind kind, String key, String fallback) {
            this.kind = kind;
            this.key = key;
            this.fallback = fallback;
        }
    }

    private final String command;
    private final GenericDialog gd;
    private final List<Field> fields = new ArrayList<Field>();
    private final Map<String, String> values = new LinkedHashMap<String, String>();
    private final boolean macro;

    CommandDialog(String command) {
        this.command = command;
        this.gd = new GenericDialog(command);
        this.macro = Macro.getOptions() != null;
    }

    boolean isMacro() {
        return macro;
    }

    /** A file path; label "Beads CSV" has key "beads". */
    CommandDialog file(String label, String fallback) {
        String key = key(label);
        gd.addFileField(label, remembered(key, fallback), 40);
        fields.add(new Field(Kind.FILE, key, fallback));
        return this;
    }

    CommandDialog folder(String label, String fallback) {
        String key = key(label);
        gd.addDirectoryField(label, remembered(key, fallback), 40);
        fields.add(new Field(Kind.FOLDER, key, fallback));
        return this;
    }

    CommandDialog text(String label, String fallback) {
        String key = key(label);
        gd.addStringField(label, remembered(key, fallback), 24);
        fields.add(new Field(Kind.TEXT, key, fallback));
        return this;
    }

    CommandDialog number(String label, double fallback, int digits, String units) {
        String key = key(label);
        gd.addNumericField(label, parsed(remembered(key, Double.toString(fallback)), fallback), digits, 10, units);
        fields.add(new Field(Kind.NUMBER, key, Double.toString(fallback)));
        return this;
    }

    CommandDialog integer(String label, long fallback, String units) {
        String key = key(label);
        gd.addNumericField(label, parsed(remembered(key, Long.toString(fallback)), fallback), 0, 10, units);
        fields.add(new Field(Kind.INTEGER, key, Long.toString(fallback)));
        return this;
    }

    CommandDialog check(String label, boolean fallback) {
        String key = key(label);
        gd.addCheckbox(label, Boolean.parseBoolean(remembered(key, Boolean.toString(fallback))));
        fields.add(new Field(Kind.CHECK, key, Boolean.toString(fallback)));
        return this;
    }

    CommandDialog choice(String label, String[] items, String fallback) {
        String key = key(label);
        String v = remembered(key, fallback);
        if (!java.util.Arrays.asList(items).contains(v)) v = fallback;
        gd.addChoice(label, items, v);
        fields.add(new Field(Kind.CHOICE, key, fallback));
        return this;
    }

    CommandDialog message(String text) {
        gd.addMessage(text);
        return this;
    }

    /** Shows the dialog (a macro call fills it from its options); false if cancelled. */
    boolean show() {
        gd.showDialog();
        if (gd.wasCanceled()) return false;
        for (Field f : fields) {
            switch (f.kind) {
                case NUMBER: {
                    double v = gd.getNextNumber();
                    if (gd.invalidNumber()) throw new IllegalArgumentException(command + ": " + f.key + " is not a number");
                    values.put(f.key, Double.toString(v));
                    break;
                }
                case INTEGER: {
                    double v = gd.getNextNumber();
                    if (gd.invalidNumber() || v != Math.rint(v)) {
                        throw new IllegalArgumentException(command + ": " + f.key + " must be a whole number, not " + v);
                    }
                    values.put(f.key, Long.toString((long) v));
                    break;
                }
                case CHECK: values.put(f.key, Boolean.toString(gd.getNextBoolean())); break;
                case CHOICE: values.put(f.key, gd.getNextChoice()); break;
                default: values.put(f.key, gd.getNextString().trim());
            }
        }
        return true;
    }

    String string(String key) {
        String v = values.get(key);
        if (v == null) throw new IllegalStateException(command + ": no field " + key);
        return v;
    }

    double number(String key) {
        return Double.parseDouble(string(key));
    }

    /** A number where 0 means "not set" (the core estimates it): NaN for 0. */
    double numberOrAuto(String key) {
        double v = number(key);
        return v == 0 ? Double.NaN : v;
    }

    long integer(String key) {
        return Long.parseLong(string(key));
    }

    boolean check(String key) {
        return Boolean.parseBoolean(string(key));
    }

    /** Stores the values for the next call from the menu (not after a macro call). */
    void remember() {
        if (macro) return;
        for (Map.Entry<String, String> e : values.entrySet()) Prefs.set(prefsKey(e.getKey()), e.getValue());
    }

    /** A remembered number, or the default if IJ_Prefs holds something else. */
    private static double parsed(String text, double fallback) {
        try {
            return Double.parseDouble(text);
        } catch (NumberFormatException e) {
            return fallback;
        }
    }

    private String remembered(String key, String fallback) {
        if (macro) return fallback;
        return Prefs.get(prefsKey(key), fallback);
    }

    private String prefsKey(String key) {
        return "tomodem." + command.toLowerCase(java.util.Locale.ROOT).replace(' ', '_') + "." + key;
    }

    /** The macro key of a label, as GenericDialog makes it: the first word, lower case. */
    static String key(String label) {
        String first = label.trim().split("[ :]")[0];
        return first.toLowerCase(java.util.Locale.ROOT);
    }
}
