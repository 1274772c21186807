package org.tomodem.core;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertThrows;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.util.Arrays;
import java.util.List;

import org.junit.jupiter.api.Test;

/**
 * The Java reader and writer of the contract's bead CSV (CONTRACT.md "Bead list"): what it
 * accepts, what it rejects with the line named, and a byte-exact round trip.
 */
class BeadListTest {
    private static BeadList parse(String text) {
        return BeadList.parse(Arrays.asList(text.split("\n", -1)), "beads.csv");
    }

    private static String error(String text) {
        return assertThrows(IllegalArgumentException.class, () -> parse(text)).getMessage();
    }

    @Test
    void readsTheRequiredColumnsAndKeepsUnknownOnes() {
        BeadList l = parse("id,x_um,y_um,z_um,r_um,status,quality,vx_um_s\n4,1.5,2,3,0.25,split,0.7,-3e-05\n");
        assertEquals(1, l.size());
        Bead b = l.beads().get(0);
        assertEquals(4, b.id);
        assertEquals(1.5, b.x, 0);
        assertEquals(0.25, b.r, 0);
        assertEquals(Bead.SPLIT, b.status);
        assertEquals("-3e-05", b.column("vx_um_s"));
        assertEquals(Arrays.asList("quality", "vx_um_s"), l.extraColumns());
    }

    @Test
    void statusMayBeAbsentAndThenReadsAsAuto() {
        BeadList l = parse("x_um,id,y_um,z_um,r_um\n1,2,3,4,5\n");
        assertEquals(Bead.AUTO, l.beads().get(0).status);
        assertEquals(2, l.beads().get(0).id);
        assertEquals("id,x_um,y_um,z_um,r_um,status\n2,1,3,4,5,auto\n", l.format());
    }

    @Test
    void rejectsBadLinesNamingFileAndLine() {
        String h = "id,x_um,y_um,z_um,r_um,status\n";
        assertTrue(error("id,x_um,y_um,z_um\n1,2,3,4\n").contains("beads.csv line 1: missing required column r_um"));
        assertTrue(error(h + "1,2,3,4,5,auto\n1,2,3,4,5,auto\n").contains("beads.csv line 3: duplicate id 1"));
        assertTrue(error(h + "1,2,x,4,5,auto\n").contains("beads.csv line 2: y_um 'x' is not a number"));
        assertTrue(error(h + "1,2,3,NaN,5,auto\n").contains("beads.csv line 2: z_um 'NaN' is not finite"));
        assertTrue(error(h + "1,2,3,4,inf,auto\n").contains("not finite"));
        assertTrue(error(h + "1,2,3,4,0,auto\n").contains("beads.csv line 2: r_um 0 is not positive"));
        assertTrue(error(h + "0,2,3,4,1,auto\n").contains("beads.csv line 2: id 0 is not positive"));
        assertTrue(error(h + "1,2,3,4,1,great\n").contains("status 'great'"));
        assertTrue(error(h + "1,2,3,4,1\n").contains("beads.csv line 2: 5 fields, the header has 6"));
        assertTrue(error("").contains("empty file"));
    }

    @Test
    void writesWhatItReadsByteForByte() {
        String text = "id,x_um,y_um,z_um,r_um,status,flag_reason,quality\n"
                + "1,100.125,0.1,1e-05,10,auto,,0.9\n2,3,4,5,6.5,flagged,bad_cut,\n";
        BeadList l = parse(text);
        String out = l.format();
        assertEquals(l.beads(), parse(out).beads());
        assertEquals("id,x_um,y_um,z_um,r_um,status,flag_reason,quality\n"
                + "1,100.125,0.1,0.00001,10,auto,,0.9\n2,3,4,5,6.5,flagged,bad_cut,\n", out);
    }

    @Test
    void numbersAreWrittenSoTheyReadBackExactly() {
        for (double v : new double[] {0.1, 1.0 / 3, 123456.789, 1e-7, 2.5e17, 275.0}) {
            assertEquals(v, Double.parseDouble(BeadList.formatNumber(v)), 0, BeadList.formatNumber(v));
        }
        assertEquals("275", BeadList.formatNumber(275.0));
    }

    @Test
    void argumentListsAreCheckedBeforeAnyNativeCall() {
        IllegalArgumentException e = assertThrows(IllegalArgumentException.class,
                () -> Segmentation.args("/no/such/scan.tif", "/tmp/x.csv", null));
        assertTrue(e.getMessage().contains("segment: tomogram: no such file: /no/such/scan.tif"), e.getMessage());
        e = assertThrows(IllegalArgumentException.class,
                () -> ArgList.of("fit-container").positiveIfSet("--hole-radius-um", -2));
        assertTrue(e.getMessage().contains("--hole-radius-um '-2.0' must be a finite number > 0"), e.getMessage());
        assertThrows(IllegalArgumentException.class, () -> ArgList.of("x").voxelIfSet("--voxel-um", "4,4"));
        assertThrows(IllegalArgumentException.class, () -> ArgList.of("x").voxelIfSet("--voxel-um", "0"));
        assertThrows(IllegalArgumentException.class, () -> ArgList.of("x").positiveIfSet("--h-um", Double.POSITIVE_INFINITY));
        assertThrows(IllegalArgumentException.class,
                () -> Analysis.sensitivityArgs(".", "I,IV", 10, 100, 5, 2, "/tmp/s"));
        assertThrows(IllegalArgumentException.class, () -> Analysis.sensitivityArgs(".", "I", 100, 10, 5, 2, "/tmp/s"));
        assertThrows(IllegalArgumentException.class, () -> Simulation.sceneArgs(".", ".", "S9_9", "/tmp/s.json", 1, false));
        List<String> w = ArgList.of("x").voxelIfSet("--voxel-um", "4, 4,8").positiveIfSet("--h-um", 2.5)
                .positiveIfSet("--skip", Double.NaN).integerIfAtLeast("--threads", 0, 1).flag("--no-refine", true)
                .words();
        assertEquals(Arrays.asList("--voxel-um", "4,4,8", "--h-um", "2.5", "--no-refine"), w);
        List<String> s = Analysis.sensitivityArgs(".", "I,III", 10, 100, 5, 2, System.getProperty("java.io.tmpdir") + "/sens").words();
        assertEquals(Arrays.asList(".", "--type", "I,III", "--eps-um", "10:100:5", "--replicates", "2", "--out",
                System.getProperty("java.io.tmpdir") + "/sens"), s);
    }
}
