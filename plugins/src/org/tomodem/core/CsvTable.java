package org.tomodem.core;

import java.io.IOException;
import java.nio.charset.StandardCharsets;
import java.nio.file.Files;
import java.nio.file.Path;
import java.util.ArrayList;
import java.util.Arrays;
import java.util.Collections;
import java.util.List;

/**
 * A CSV file the commands write (energy.csv, runs.csv, profile_axial.csv, pairs.csv, ...) as
 * columns by header name, for tables and plots: no parsing of meaning, only reading columns.
 *
 * <pre>
 *   CsvTable e = CsvTable.read(Paths.get("sim/energy.csv"));
 *   double[] t = e.numbers("time_s");
 * </pre>
 */
public final class CsvTable {
    private final String source;
    private final List<String> header;
    private final List<String[]> rows;

    private CsvTable(String source, List<String> header, List<String[]> rows) {
        this.source = source;
        this.header = header;
        this.rows = rows;
    }

    public static CsvTable read(Path path) throws IOException {
        List<String> lines = Files.readAllLines(path, StandardCharsets.UTF_8);
        if (lines.isEmpty()) throw new IllegalArgumentException(path + ": empty file, expected a CSV header");
        List<String> header = Arrays.asList(lines.get(0).replace("\uFEFF", "").trim().split(",", -1));
        List<String[]> rows = new ArrayList<String[]>();
        for (int i = 1; i < lines.size(); i++) {
            String l = lines.get(i).trim();
            if (l.isEmpty()) continue;
            String[] f = l.split(",", -1);
            if (f.length != header.size()) {
                throw new IllegalArgumentException(path + ":" + (i + 1) + ": " + f.length + " fields, the header has "
                        + header.size());
            }
            rows.add(f);
        }
        return new CsvTable(path.toString(), Collections.unmodifiableList(header), rows);
    }

    public List<String> header() {
        return header;
    }

    public int rows() {
        return rows.size();
    }

    public boolean has(String column) {
        return header.contains(column);
    }

    /** The column as text. */
    public String[] texts(String column) {
        int c = index(column);
        String[] out = new String[rows.size()];
        for (int i = 0; i < out.length; i++) out[i] = rows.get(i)[c].trim();
        return out;
    }

    /** The column as numbers ("true"/"false" as 1/0, anything else that is not a number NaN). */
    public double[] numbers(String column) {
        String[] t = texts(column);
        double[] out = new double[t.length];
        for (int i = 0; i < t.length; i++) out[i] = toNumber(t[i]);
        return out;
    }

    public static double toNumber(String t) {
        if (t.equals("true")) return 1;
        if (t.equals("false")) return 0;
        try {
            return Double.parseDouble(t);
        } catch (NumberFormatException e) {
            return Double.NaN;
        }
    }

    private int index(String column) {
        int c = header.indexOf(column);
        if (c < 0) throw new IllegalArgumentException(source + ": no column " + column + " (has " + String.join(",", header) + ")");
        return c;
    }
}
