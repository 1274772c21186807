package org.tomodem.ij;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;

import java.util.Map;

import org.junit.jupiter.api.Test;

/**
 * Edit Beads reads its macro options as words: a key inside a bracketed path is not a key
 * (ImageJ's Macro.getValue finds "r=" in "[/d/r=5/beads.csv]" and returns "5/beads.csv]").
 */
class EditBeadsOptionsTest {
    @Test
    void keysInsideBracketedPathsAreNotKeys() {
        Map<String, String> o = EditBeads.parse("beads=[/tmp/for=x/r=5/my beads.csv] action=add x=300 y=310 z=60 r=11");
        assertEquals("/tmp/for=x/r=5/my beads.csv", o.get("beads"));
        assertEquals("11", o.get("r"));
        assertEquals("300", o.get("x"));
        assertEquals("add", o.get("action"));
    }

    @Test
    void similarKeysAndFlagsAreKeptApart() {
        Map<String, String> o = EditBeads.parse("id2=4 id=3  open");
        assertEquals("3", o.get("id"));
        assertEquals("4", o.get("id2"));
        assertEquals("true", o.get("open"));
        assertFalse(o.containsKey(""));
    }
}
