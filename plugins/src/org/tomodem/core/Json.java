package org.tomodem.core;

import java.util.ArrayList;
import java.util.LinkedHashMap;
import java.util.List;
import java.util.Map;

/**
 * A small JSON reader and writer for the files the commands write (summary.json, compare
 * output, container JSON) and the editor journal: objects become LinkedHashMap (key order
 * kept), arrays ArrayList, numbers Double, plus String, Boolean and null. Enough for the
 * contract's files; the native io module stays the reference for reading them in earnest.
 *
 * <pre>
 *   Map&lt;String, Object&gt; s = Json.object(new String(Files.readAllBytes(p), UTF_8), p.toString());
 *   double eta = Json.number(s, "eta_um", p.toString());
 * </pre>
 */
public final class Json {
    private final String text;
    private final String source;
    private int pos;

    private Json(String text, String source) {
        this.text = text;
        this.source = source;
    }

    /** Parses one JSON value; source names the file (and line) in errors. */
    public static Object parse(String text, String source) {
        Json j = new Json(text, source);
        j.space();
        Object v = j.value();
        j.space();
        if (j.pos != text.length()) throw j.error("text after the JSON value");
        return v;
    }

    /** Parses a JSON object. */
    @SuppressWarnings("unchecked")
    public static Map<String, Object> object(String text, String source) {
        Object v = parse(text, source);
        if (!(v instanceof Map)) throw new IllegalArgumentException(source + ": not a JSON object");
        return (Map<String, Object>) v;
    }

    /** The number under key; IllegalArgumentException naming source and key if absent or not a number. */
    public static double number(Map<String, Object> o, String key, String source) {
        Object v = o.get(key);
        if (!(v instanceof Double)) throw new IllegalArgumentException(source + ": key '" + key + "' is not a number");
        return (Double) v;
    }

    /** The number under key, or fallback if the key is absent. */
    public static double number(Map<String, Object> o, String key, double fallback, String source) {
        return o.containsKey(key) ? number(o, key, source) : fallback;
    }

    /** A three-number array under key. */
    public static double[] vector3(Map<String, Object> o, String key, String source) {
        Object v = o.get(key);
        if (!(v instanceof List) || ((List<?>) v).size() != 3) {
            throw new IllegalArgumentException(source + ": key '" + key + "' is not an array of 3 numbers");
        }
        double[] out = new double[3];
        for (int i = 0; i < 3; i++) {
            Object e = ((List<?>) v).get(i);
            if (!(e instanceof Double)) throw new IllegalArgumentException(source + ": key '" + key + "'[" + i + "] is not a number");
            out[i] = (Double) e;
        }
        return out;
    }

    /** Writes a value (Map, List, Number, String, Boolean, null) as compact JSON. */
    public static String write(Object v) {
        StringBuilder s = new StringBuilder();
        write(v, s);
        return s.toString();
    }

    private static void write(Object v, StringBuilder s) {
        if (v == null) {
            s.append("null");
        } else if (v instanceof Map) {
            s.append('{');
            boolean first = true;
            for (Map.Entry<?, ?> e : ((Map<?, ?>) v).entrySet()) {
                if (!first) s.append(',');
                first = false;
                string(String.valueOf(e.getKey()), s);
                s.append(':');
                write(e.getValue(), s);
            }
            s.append('}');
        } else if (v instanceof List) {
            s.append('[');
            boolean first = true;
            for (Object e : (List<?>) v) {
                if (!first) s.append(',');
                first = false;
                write(e, s);
            }
            s.append(']');
        } else if (v instanceof Double || v instanceof Float) {
            double d = ((Number) v).doubleValue();
            if (Double.isNaN(d) || Double.isInfinite(d)) throw new IllegalArgumentException("JSON cannot hold " + d);
            s.append(BeadList.formatNumber(d));
        } else if (v instanceof Number || v instanceof Boolean) {
            s.append(v);
        } else {
            string(v.toString(), s);
        }
    }

    private static void string(String t, StringBuilder s) {
        s.append('"');
        for (int i = 0; i < t.length(); i++) {
            char c = t.charAt(i);
            switch (c) {
                case '"': s.append("\\\""); break;
                case '\\': s.append("\\\\"); break;
                case '\n': s.append("\\n"); break;
                case '\r': s.append("\\r"); break;
                case '\t': s.append("\\t"); break;
                default:
                    if (c < 0x20) s.append(String.format("\\u%04x", (int) c));
                    else s.append(c);
            }
        }
        s.append('"');
    }

    private Object value() {
        if (pos >= text.length()) throw error("unexpected end");
        char c = text.charAt(pos);
        if (c == '{') return obj();
        if (c == '[') return arr();
        if (c == '"') return str();
        if (text.startsWith("true", pos)) { pos += 4; return Boolean.TRUE; }
        if (text.startsWith("false", pos)) { pos += 5; return Boolean.FALSE; }
        if (text.startsWith("null", pos)) { pos += 4; return null; }
        return num();
    }

    private Map<String, Object> obj() {
        Map<String, Object> m = new LinkedHashMap<String, Object>();
        pos++;
        space();
        if (peek() == '}') { pos++; return m; }
        while (true) {
            space();
            if (peek() != '"') throw error("expected a key");
            String k = str();
            space();
            if (peek() != ':') throw error("expected ':'");
            pos++;
            space();
            m.put(k, value());
            space();
            char c = peek();
            pos++;
            if (c == '}') return m;
            if (c != ',') throw error("expected ',' or '}'");
        }
    }

    private List<Object> arr() {
        List<Object> l = new ArrayList<Object>();
        pos++;
        space();
        if (peek() == ']') { pos++; return l; }
        while (true) {
            space();
            l.add(value());
            space();
            char c = peek();
            pos++;
            if (c == ']') return l;
            if (c != ',') throw error("expected ',' or ']'");
        }
    }

    private String str() {
        StringBuilder s = new StringBuilder();
        pos++;
        while (true) {
            if (pos >= text.length()) throw error("unterminated string");
            char c = text.charAt(pos++);
            if (c == '"') return s.toString();
            if (c != '\\') { s.append(c); continue; }
            if (pos >= text.length()) throw error("unterminated string");
            char e = text.charAt(pos++);
            switch (e) {
                case 'n': s.append('\n'); break;
                case 't': s.append('\t'); break;
                case 'r': s.append('\r'); break;
                case 'b': s.append('\b'); break;
                case 'f': s.append('\f'); break;
                case 'u':
                    if (pos + 4 > text.length()) throw error("bad \\u escape");
                    try {
                        s.append((char) Integer.parseInt(text.substring(pos, pos + 4), 16));
                    } catch (NumberFormatException x) {
                        throw error("bad \\u escape");
                    }
                    pos += 4;
                    break;
                default: s.append(e);
            }
        }
    }

    private Double num() {
        int start = pos;
        while (pos < text.length() && "+-0123456789.eE".indexOf(text.charAt(pos)) >= 0) pos++;
        if (start == pos) throw error("unexpected '" + text.charAt(pos) + "'");
        try {
            return Double.valueOf(text.substring(start, pos));
        } catch (NumberFormatException e) {
            throw error("bad number '" + text.substring(start, pos) + "'");
        }
    }

    private char peek() {
        if (pos >= text.length()) throw error("unexpected end");
        return text.charAt(pos);
    }

    private void space() {
        while (pos < text.length() && Character.isWhitespace(text.charAt(pos))) pos++;
    }

    private IllegalArgumentException error(String why) {
        return new IllegalArgumentException(source + ": JSON " + why + " at character " + pos);
    }
}
