package org.tomodem.ij.edit;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertNotNull;
import static org.junit.jupiter.api.Assertions.assertNull;
import static org.junit.jupiter.api.Assertions.assertThrows;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.io.IOException;
import java.nio.charset.StandardCharsets;
import java.nio.file.Files;
import java.nio.file.Path;
import java.util.ArrayList;
import java.util.Arrays;
import java.util.List;

import org.junit.jupiter.api.BeforeEach;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;

import org.tomodem.core.Bead;
import org.tomodem.core.BeadList;

/**
 * The bead editor's model (issue 8, item 5): every action, its undo and redo, selection and
 * flagged-bead navigation, the journal after every edit and its replay after a crash, and the
 * atomic save. The list is five beads written by hand, so each expected value is known.
 */
class BeadEditorTest {
    static final String CSV = "id,x_um,y_um,z_um,r_um,status,flag_reason,quality\n"
            + "1,100,100,100,10,auto,,0.9\n"
            + "2,130,100,100,10,flagged,under_segmented,0.4\n"
            + "3,100,140,100,20,auto,,0.8\n"
            + "7,200,200,50,12.5,flagged,bad_cut,\n"
            + "9,50,50,150,8,merged,,\n";

    @TempDir
    Path dir;
    Path csv;

    @BeforeEach
    void writeList() throws IOException {
        csv = dir.resolve("beads.csv");
        Files.write(csv, CSV.getBytes(StandardCharsets.UTF_8));
    }

    private BeadEditor open() throws IOException {
        return BeadEditor.open(csv, true);
    }

    /** A splitter that halves a bead along x into k equal-volume spheres (stands in for the native one). */
    static final class AlongX implements BeadSplitter {
        String reason;
        int calls;

        @Override
        public String unavailableReason() {
            return reason;
        }

        @Override
        public List<Bead> split(BeadList all, Bead t, int k) {
            calls++;
            double r = t.r / Math.cbrt(k);
            List<Bead> parts = new ArrayList<>();
            for (int i = 0; i < k; i++) parts.add(new Bead(t.id, t.x - t.r + r + i * 2 * r, t.y, t.z, r, Bead.AUTO));
            return parts;
        }
    }

    @Test
    void deleteRemovesTheBeadAndUndoRestoresItInPlace() throws IOException {
        BeadEditor ed = open();
        ed.delete(3);
        assertEquals(4, ed.size());
        assertNull(ed.find(3));
        assertTrue(ed.undo());
        assertEquals(BeadList.parse(Arrays.asList(CSV.split("\n")), "x").beads(), ed.beads());
        assertTrue(ed.redo());
        assertNull(ed.find(3));
        assertThrows(IllegalArgumentException.class, () -> ed.delete(3));
    }

    @Test
    void addGivesTheNextFreeIdAndManualStatusAndUndoRemovesIt() throws IOException {
        BeadEditor ed = open();
        ed.add(0, 300, 300, 60, 11);
        Bead b = ed.get(10);
        assertEquals(Bead.MANUAL, b.status);
        assertEquals(300, b.x, 0);
        assertEquals(11, b.r, 0);
        assertEquals(10L, ed.selected().id);
        assertEquals(5, ed.beads().indexOf(b), "an added bead goes to the end of the list");
        ed.undo();
        assertNull(ed.find(10));
        // An undone id is not reused: a redo and a later add cannot collide.
        ed.add(0, 1, 2, 3, 4);
        assertNotNull(ed.find(11));
        assertThrows(IllegalArgumentException.class, () -> ed.add(11, 1, 2, 3, 4));
        assertThrows(IllegalArgumentException.class, () -> ed.add(0, 1, 2, 3, 0));
        assertThrows(IllegalArgumentException.class, () -> ed.add(0, Double.NaN, 2, 3, 1));
    }

    @Test
    void moveAndResizeMakeTheBeadManualAndClearItsFlag() throws IOException {
        BeadEditor ed = open();
        ed.move(2, 131.5, 99, 101);
        Bead b = ed.get(2);
        assertEquals(131.5, b.x, 0);
        assertEquals(99, b.y, 0);
        assertEquals(101, b.z, 0);
        assertEquals(Bead.MANUAL, b.status);
        assertEquals("", b.flagReason());
        assertEquals("0.4", b.column("quality"), "other columns are kept");
        ed.resize(2, 9.25);
        assertEquals(9.25, ed.get(2).r, 0);
        assertThrows(IllegalArgumentException.class, () -> ed.resize(2, -1));
        ed.undo();
        assertEquals(10, ed.get(2).r, 0);
        ed.undo();
        Bead back = ed.get(2);
        assertEquals(130, back.x, 0);
        assertEquals(Bead.FLAGGED, back.status);
        assertEquals("under_segmented", back.flagReason());
        assertFalse(ed.canUndo());
        ed.redo();
        ed.redo();
        assertEquals(9.25, ed.get(2).r, 0);
        assertEquals(131.5, ed.get(2).x, 0);
        assertFalse(ed.canRedo());
    }

    @Test
    void mergeConservesVolumeAtTheVolumeWeightedCentre() throws IOException {
        BeadEditor ed = open();
        ed.merge(1, 3);  // r 10 at (100,100,100) and r 20 at (100,140,100): volumes 1 : 8
        Bead m = ed.get(1);
        assertNull(ed.find(3));
        assertEquals(4, ed.size());
        assertEquals(Bead.MERGED, m.status);
        assertEquals(Math.cbrt(1000 + 8000), m.r, 1e-12);
        assertEquals(100, m.x, 1e-12);
        assertEquals(100 + 40.0 * 8 / 9, m.y, 1e-12);
        assertEquals(0, ed.beads().indexOf(m), "the merged bead takes the first bead's place");
        assertEquals(m.volume(), 4.0 / 3 * Math.PI * (1000 + 8000), 1e-6);
        assertThrows(IllegalArgumentException.class, () -> ed.merge(1, 1));
        ed.undo();
        assertEquals(BeadList.parse(Arrays.asList(CSV.split("\n")), "x").beads(), ed.beads());
        // The second bead before the first in the list: the merged one still sits at the first's place.
        ed.merge(7, 2);
        assertEquals(Arrays.asList(1L, 3L, 7L, 9L), ids(ed));
        assertEquals("", ed.get(7).flagReason());
    }

    @Test
    void splitReplacesTheBeadByItsPartsWithNewIdsAndUndoBringsItBack() throws IOException {
        BeadEditor ed = open();
        AlongX s = new AlongX();
        ed.split(2, 2, s);
        assertEquals(Arrays.asList(1L, 2L, 10L, 3L, 7L, 9L), ids(ed));
        assertEquals(Bead.SPLIT, ed.get(2).status);
        assertEquals(Bead.SPLIT, ed.get(10).status);
        assertEquals(10 / Math.cbrt(2), ed.get(10).r, 1e-12);
        assertEquals("", ed.get(2).flagReason());
        assertEquals(1, s.calls);
        ed.undo();
        assertEquals(Bead.FLAGGED, ed.get(2).status);
        assertNull(ed.find(10));
        ed.redo();
        assertEquals(1, s.calls, "redo re-applies the stored parts, the splitter is not called again");
        assertNotNull(ed.find(10));
    }

    @Test
    void splitSaysWhyWhenUnavailableAndChangesNothing() throws IOException {
        BeadEditor ed = open();
        AlongX s = new AlongX();
        s.reason = "this build of the native core has no 'split' command";
        IllegalStateException e = assertThrows(IllegalStateException.class, () -> ed.split(2, 2, s));
        assertTrue(e.getMessage().contains("no 'split' command"), e.getMessage());
        assertEquals(5, ed.size());
        assertFalse(ed.canUndo());
        assertThrows(IllegalArgumentException.class, () -> ed.split(2, 1, new AlongX()));
        assertThrows(IllegalStateException.class, () -> ed.split(2, 2, null));
    }

    @Test
    void statusEditFlagsAndUnflags() throws IOException {
        BeadEditor ed = open();
        ed.setStatus(7, Bead.MANUAL);
        assertEquals("", ed.get(7).flagReason());
        assertEquals(1, ed.flaggedCount());
        assertThrows(IllegalArgumentException.class, () -> ed.setStatus(7, "fine"));
        ed.undo();
        assertEquals("bad_cut", ed.get(7).flagReason());
        assertEquals(2, ed.flaggedCount());
    }

    @Test
    void nextAndPreviousFlaggedWrapAroundInListOrder() throws IOException {
        BeadEditor ed = open();
        assertEquals(2, ed.nextFlagged().id);
        assertEquals(7, ed.nextFlagged().id);
        assertEquals(2, ed.nextFlagged().id);
        assertEquals(7, ed.previousFlagged().id);
        ed.select(9);
        assertEquals(2, ed.nextFlagged().id);
        ed.setStatus(2, Bead.MANUAL);
        ed.setStatus(7, Bead.MANUAL);
        assertNull(ed.nextFlagged());
    }

    @Test
    void selectionFollowsClicksAndMergeSelection() throws IOException {
        BeadEditor ed = open();
        assertEquals(3, ed.beadAt(100, 135, 100).id);
        assertEquals(1, ed.beadAt(101, 101, 95).id);
        assertNull(ed.beadAt(160, 160, 100));
        assertEquals(2, ed.beadAt(125, 100, 100).id);
        assertNull(ed.beadAt(100, 100, 110.5), "above bead 1's top");
        ed.select(1);
        ed.toggleSelection(3);
        assertEquals(Arrays.asList(1L, 3L), ed.selection());
        ed.toggleSelection(3);
        assertEquals(Arrays.asList(1L), ed.selection());
        ed.delete(1);
        assertTrue(ed.selection().isEmpty());
        assertEquals(6.0, BeadEditor.sectionRadius(new Bead(1, 0, 0, 0, 10, Bead.AUTO), 8), 1e-12);
        assertTrue(Double.isNaN(BeadEditor.sectionRadius(new Bead(1, 0, 0, 0, 10, Bead.AUTO), 10.5)));
    }

    @Test
    void listenersHearEveryEditUndoAndRedo() throws IOException {
        BeadEditor ed = open();
        int[] heard = {0};
        ed.addListener(e -> heard[0]++);
        ed.delete(9);
        ed.undo();
        ed.redo();
        assertEquals(3, heard[0]);
    }

    @Test
    void macroOptionsRepeatTheEdit() throws IOException {
        BeadEditor ed = open();
        assertEquals("action=delete id=3", ed.delete(3).macroOptions());
        assertEquals("action=move id=2 x=131.5 y=99 z=101", ed.move(2, 131.5, 99, 101).macroOptions());
        assertEquals("action=merge id=1 id2=2", ed.merge(1, 2).macroOptions());
        assertEquals("action=split id=7 k=3", ed.split(7, 3, new AlongX()).macroOptions());
        assertEquals("action=status id=9 status=flagged", ed.setStatus(9, Bead.FLAGGED).macroOptions());
    }

    @Test
    void journalHasOneLinePerEditOnDiskAfterEachEdit() throws IOException {
        BeadEditor ed = open();
        Path j = dir.resolve("beads.edits.jsonl");
        assertEquals(j, ed.journalPath());
        ed.delete(3);
        assertEquals(1, Files.readAllLines(j).size());
        ed.move(1, 1, 2, 3);
        ed.undo();
        List<String> lines = Files.readAllLines(j);
        assertEquals(3, lines.size());
        assertTrue(lines.get(0).startsWith("{\"seq\":1,\"action\":\"delete\""), lines.get(0));
        assertTrue(lines.get(2).contains("\"action\":\"undo\""), lines.get(2));
    }

    @Test
    void replayingTheJournalAfterACrashRestoresTheUnsavedEdits() throws IOException {
        BeadEditor ed = open();
        ed.delete(3);
        ed.merge(1, 2);
        ed.split(7, 2, new AlongX());
        ed.resize(9, 7.5);
        ed.undo();
        ed.add(0, 10, 20, 30, 5);
        String expected = ed.list().format();
        // The session dies here: nothing saved. A new one restores from the journal alone.
        BeadEditor again = open();
        assertEquals(CSV, new String(Files.readAllBytes(csv), StandardCharsets.UTF_8));
        assertEquals(6, again.pendingJournalLines());
        assertEquals(6, again.restore());
        assertEquals(expected, again.list().format());
        // The restored session carries on: undo goes back through the replayed edits.
        again.undo();
        again.redo();
        assertEquals(expected, again.list().format());
        again.save();
        assertEquals(0, open().pendingJournalLines(), "a save marks the journal");
    }

    @Test
    void aJournalCutInTheMiddleOfItsLastLineStillReplaysTheLinesBefore() throws IOException {
        BeadEditor ed = open();
        ed.delete(3);
        ed.delete(9);
        Path j = ed.journalPath();
        byte[] all = Files.readAllBytes(j);
        Files.write(j, Arrays.copyOf(all, all.length - 25));
        BeadEditor again = open();
        assertEquals(1, again.restore());
        assertNull(again.find(3));
        assertNotNull(again.find(9));
    }

    @Test
    void aJournalThatDoesNotMatchTheListIsRefusedNamingTheLine() throws IOException {
        BeadEditor ed = open();
        ed.delete(3);
        Files.write(csv, CSV.replace("3,100,140,100,20", "3,100,141,100,20").getBytes(StandardCharsets.UTF_8));
        IllegalArgumentException e = assertThrows(IllegalArgumentException.class, () -> open().restore());
        assertTrue(e.getMessage().contains("beads.edits.jsonl (seq 1)"), e.getMessage());
    }

    @Test
    void discardingPendingEditsStartsTheJournalAfresh() throws IOException {
        open().delete(3);
        BeadEditor ed = open();
        assertEquals(1, ed.pendingJournalLines());
        ed.discardPending();
        assertEquals(0, ed.pendingJournalLines());
        ed.delete(9);
        BeadEditor again = open();
        assertEquals(1, again.restore());
        assertNotNull(again.find(3));
        assertNull(again.find(9));
    }

    @Test
    void saveIsAtomicAndRoundTripsEveryColumn() throws IOException {
        BeadEditor ed = open();
        ed.save();
        assertEquals(CSV, new String(Files.readAllBytes(csv), StandardCharsets.UTF_8));
        ed.resize(1, 10.125);
        ed.save();
        BeadList back = BeadList.read(csv);
        assertEquals(10.125, back.beads().get(0).r, 0);
        assertEquals("0.9", back.beads().get(0).column("quality"));
        // Only the list and its journal are in the folder: no temporary file is left.
        List<String> names = new ArrayList<>();
        try (java.util.stream.Stream<Path> s = Files.list(dir)) {
            s.forEach(p -> names.add(p.getFileName().toString()));
        }
        names.sort(null);
        assertEquals(Arrays.asList("beads.csv", "beads.edits.jsonl"), names);
        // A save that cannot be written leaves the old file whole.
        Path blocked = dir.resolve("sub");
        Files.createDirectories(blocked.resolve("beads.csv"));
        assertThrows(IOException.class, () -> ed.saveAs(blocked.resolve("beads.csv")));
        assertEquals(10.125, BeadList.read(csv).beads().get(0).r, 0);
    }

    @Test
    void undoAndRedoWithNothingToDoReturnFalse() throws IOException {
        BeadEditor ed = open();
        assertFalse(ed.undo());
        assertFalse(ed.redo());
        ed.delete(1);
        ed.undo();
        ed.move(3, 0, 0, 0);
        assertFalse(ed.redo(), "a new edit clears the redo stack");
    }

    @Test
    void theNativeSplitCallNamesTheBeadTheCountAndTheTomograph() throws IOException {
        Path tomogram = Files.write(dir.resolve("scan.tif"), new byte[] {1});
        List<String> w = NativeSplitter.args(csv.toString(), 812, 3, tomogram.toString(), "4", dir.resolve("parts.csv").toString())
                .words();
        assertEquals(Arrays.asList(csv.toString(), "--id", "812", "--k", "3", "--image", tomogram.toString(), "--voxel-um",
                "4", "--out", dir.resolve("parts.csv").toString()), w);
        assertEquals("no tomograph is given (image=...)", new NativeSplitter("", "", null).unavailableReason());
    }

    /** A refitter that moves a bead by (1, -2, 0.5) um and grows it by 0.25 um, quality 0.97. */
    static final class Shift implements BeadRefitter {
        String reason;
        boolean fail;

        @Override
        public String unavailableReason() {
            return reason;
        }

        @Override
        public Bead refit(BeadList all, Bead t) {
            if (fail) return null;
            return new Bead(t.id, t.x + 1, t.y - 2, t.z + 0.5, t.r + 0.25, Bead.AUTO).withColumn("quality", "0.97");
        }
    }

    @Test
    void refitMovesTheBeadKeepsItsStatusAndUndoBringsItBack() throws IOException {
        BeadEditor ed = open();
        BeadEditor.Edit e = ed.refit(2, new Shift());
        assertEquals("action=refit id=2", e.macroOptions());
        Bead b = ed.get(2);
        assertEquals(131, b.x, 0);
        assertEquals(98, b.y, 0);
        assertEquals(100.5, b.z, 0);
        assertEquals(10.25, b.r, 0);
        assertEquals(Bead.FLAGGED, b.status, "a re-fit is not a hand edit: the status stays");
        assertEquals("under_segmented", b.flagReason());
        assertEquals("0.97", b.column("quality"));
        assertEquals(Arrays.asList(1L, 2L, 3L, 7L, 9L), ids(ed));
        ed.undo();
        assertEquals(130, ed.get(2).x, 0);
        assertEquals("0.4", ed.get(2).column("quality"));
        ed.redo();
        assertEquals(98, ed.get(2).y, 0);
    }

    @Test
    void refitSaysWhyWhenUnavailableOrFailedAndChangesNothing() throws IOException {
        BeadEditor ed = open();
        Shift s = new Shift();
        s.reason = "no tomograph is given (image=...)";
        IllegalStateException e = assertThrows(IllegalStateException.class, () -> ed.refit(2, s));
        assertTrue(e.getMessage().contains("no tomograph"), e.getMessage());
        s.reason = null;
        s.fail = true;
        e = assertThrows(IllegalStateException.class, () -> ed.refit(2, s));
        assertTrue(e.getMessage().contains("failed"), e.getMessage());
        assertThrows(IllegalArgumentException.class, () -> ed.refit(812, new Shift()));
        assertThrows(IllegalStateException.class, () -> ed.refit(2, null));
        assertFalse(ed.canUndo());
        assertEquals(130, ed.get(2).x, 0);
    }

    @Test
    void anEditOfTheBeadWhileItsSplitRunsDropsTheSplit() throws IOException {
        final BeadEditor ed = open();
        BeadSplitter meanwhile = new BeadSplitter() {
            @Override
            public String unavailableReason() {
                return null;
            }

            @Override
            public List<Bead> split(BeadList all, Bead t, int k) {
                try {
                    ed.resize(t.id, 11);  // the person resized it while the native split ran
                } catch (IOException x) {
                    throw new AssertionError(x);
                }
                return new AlongX().split(all, t, k);
            }
        };
        IllegalStateException e = assertThrows(IllegalStateException.class, () -> ed.split(2, 2, meanwhile));
        assertTrue(e.getMessage().contains("edited while its split ran"), e.getMessage());
        assertEquals(11, ed.get(2).r, 0);
        assertEquals(5, ed.size());
    }

    @Test
    void splitPartsCarryTheirOwnQualityNotTheWholeBeads() throws IOException {
        BeadEditor ed = open();
        ed.split(2, 2, new AlongX());
        assertEquals("", ed.get(2).column("quality"), "the flagged bead's 0.4 is not its parts'");
    }

    @Test
    void theNativeRefitCallNamesTheBeadAndTheTomograph() throws IOException {
        Path tomogram = Files.write(dir.resolve("scan.tif"), new byte[] {1});
        Path container = Files.write(dir.resolve("container.json"), new byte[] {'{', '}'});
        List<String> w = NativeRefitter.args(csv.toString(), 7, tomogram.toString(), "", container.toString(),
                dir.resolve("refit.csv").toString()).words();
        assertEquals(Arrays.asList(csv.toString(), "--gray", tomogram.toString(), "--id", "7", "--container",
                container.toString(), "--out", dir.resolve("refit.csv").toString()), w);
        assertEquals(Arrays.asList(csv.toString(), "--id", "5", "--k", "2", "--image", tomogram.toString(), "--container",
                container.toString(), "--out", "p.csv"),
                NativeSplitter.args(csv.toString(), 5, 2, tomogram.toString(), "", container.toString(), "p.csv").words());
        assertEquals("no tomograph is given (image=...)", new NativeRefitter("", "", null).unavailableReason());
        assertTrue(new NativeRefitter(dir.resolve("none.tif").toString(), "", null).unavailableReason().contains("does not exist"));
    }

    private static List<Long> ids(BeadEditor ed) {
        List<Long> out = new ArrayList<>();
        for (Bead b : ed.beads()) out.add(b.id);
        return out;
    }
}
