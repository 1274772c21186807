package org.tomodem.ij;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;

import java.nio.file.Path;
import java.nio.file.Paths;
import java.util.Collections;
import java.util.Map;

import org.tomodem.core.BeadList;
import org.tomodem.ij.edit.BeadEditor;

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

    /**
     * The recorder's line for an edit made in the view (Recorder / Macro.getOptions round trip):
     * a split or re-fit names the tomograph, so it replays in a fresh ImageJ in batch; the
     * options read back from the recorded line are those of the edit.
     */
    @Test
    void recordedSplitNamesTheTomographAndReadsBackAsTheSameEdit() {
        Path csv = Paths.get("/d/my beads.csv");
        BeadEditor ed = new BeadEditor(new BeadList(Collections.emptyList(), Collections.emptyList()), csv, null);
        EditBeads.Session s = new EditBeads.Session(ed);
        s.image = "/d/scan1.tif";
        s.voxelUm = "4";
        String line = s.recorded(ed, "action=split id=812 k=3");
        assertEquals("run(\"Edit Beads\", \"beads=[" + csv.toAbsolutePath() + "] action=split id=812 k=3 image=[/d/scan1.tif]"
                + " voxel_size=[4]\");\n", line);
        String options = line.substring(line.indexOf(", \"") + 3, line.lastIndexOf("\");"));
        Map<String, String> o = EditBeads.parse(options);
        assertEquals("split", o.get("action"));
        assertEquals("812", o.get("id"));
        assertEquals("3", o.get("k"));
        assertEquals("/d/scan1.tif", o.get("image"));
        assertEquals("4", o.get("voxel_size"));
        assertEquals(csv.toAbsolutePath().toString(), o.get("beads"));
        assertEquals("run(\"Edit Beads\", \"beads=[" + csv.toAbsolutePath() + "] action=delete id=5\");\n",
                s.recorded(ed, "action=delete id=5"), "an edit without native work needs no tomograph");
        assertEquals("refit", EditBeads.parse(s.recorded(ed, "action=refit id=5").split("\", \"")[1]).get("action"));
    }
}
