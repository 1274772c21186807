package org.tomodem.ij.edit;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertThrows;
import static org.junit.jupiter.api.Assertions.assertTrue;

import ij.IJ;

import java.awt.event.KeyEvent;
import java.io.IOException;
import java.nio.charset.StandardCharsets;
import java.nio.file.Files;
import java.nio.file.Path;
import java.util.List;
import java.util.concurrent.CountDownLatch;
import java.util.concurrent.TimeUnit;
import java.util.concurrent.atomic.AtomicReference;

import org.junit.jupiter.api.AfterEach;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;

import org.tomodem.core.Bead;
import org.tomodem.core.BeadList;
import org.tomodem.core.CancelledException;
import org.tomodem.core.NativeDiagnostics;
import org.tomodem.ij.ImageJProgress;

/**
 * Esc cancels the editor's long native work (issue 8, item 1): ImageJProgress turns ImageJ's
 * Esc flag into a false from the listener, which stops the native work with
 * CancelledException; and a split runs outside the editor's lock, so the view (the event
 * thread that delivers Esc) can read the list and take keys while it runs.
 */
class EscapeCancelsTest {
    @TempDir
    Path dir;

    @AfterEach
    void clearEscape() {
        IJ.resetEscape();
    }

    @Test
    void escPressedMakesTheListenerCancelAndANewCommandStartsClear() {
        ImageJProgress p = new ImageJProgress("Edit Beads: split");
        assertTrue(p.progress(0.1, "preprocess"));
        IJ.setKeyDown(KeyEvent.VK_ESCAPE);  // what EditorView does with Esc while a split runs
        assertFalse(p.progress(0.2, "preprocess"));
        assertTrue(new ImageJProgress("Edit Beads: re-fit").progress(0.0, "refine"), "a new command clears a stale Esc");
    }

    @Test
    void escCancelsRunningNativeWork() {
        final ImageJProgress p = new ImageJProgress("Edit Beads: split");
        final int[] seen = {0};
        CancelledException e = assertThrows(CancelledException.class, () -> NativeDiagnostics.countSteps(1000, "split",
                (f, s) -> {
                    if (++seen[0] == 5) IJ.setKeyDown(KeyEvent.VK_ESCAPE);
                    return p.progress(f, s);
                }));
        assertTrue(e.getMessage().contains("split"), e.getMessage());
        assertEquals(5, seen[0], "the native work stopped at the first report after Esc");
    }

    @Test
    void theListStaysReadableAndAnEscStopsTheSplitWhileItRuns() throws Exception {
        Path csv = dir.resolve("beads.csv");
        Files.write(csv, "id,x_um,y_um,z_um,r_um,status\n1,10,10,10,5,flagged\n2,30,10,10,5,auto\n"
                .getBytes(StandardCharsets.UTF_8));
        final BeadEditor ed = BeadEditor.open(csv, true);
        final CountDownLatch started = new CountDownLatch(1);
        BeadSplitter slow = new BeadSplitter() {
            @Override
            public String unavailableReason() {
                return null;
            }

            @Override
            public List<Bead> split(BeadList all, Bead t, int k) {
                ImageJProgress p = new ImageJProgress("Edit Beads: split");
                started.countDown();
                // Native work reporting until it is cancelled (at most 10 s).
                long end = System.nanoTime() + 10_000_000_000L;
                while (System.nanoTime() < end) {
                    NativeDiagnostics.countSteps(1000, "split", (f, s) -> {
                        try {
                            Thread.sleep(1);
                        } catch (InterruptedException ignored) {
                            Thread.currentThread().interrupt();
                        }
                        return p.progress(f, s);
                    });
                }
                throw new AssertionError("the split was not cancelled");
            }
        };
        final AtomicReference<Throwable> thrown = new AtomicReference<>();
        Thread t = new Thread(() -> {
            try {
                ed.split(1, 2, slow);
            } catch (Throwable x) {
                thrown.set(x);
            }
        });
        t.start();
        assertTrue(started.await(10, TimeUnit.SECONDS));
        // The view's reads do not wait for the split (they would block the event thread).
        long t0 = System.nanoTime();
        assertEquals(2, ed.beads().size());
        assertEquals(1, ed.flaggedCount());
        assertTrue(System.nanoTime() - t0 < 2_000_000_000L, "reading the list waited for the split");
        IJ.setKeyDown(KeyEvent.VK_ESCAPE);
        t.join(10000);
        assertFalse(t.isAlive(), "Esc did not stop the split");
        assertTrue(thrown.get() instanceof CancelledException, "split ended with " + thrown.get());
        assertEquals(2, ed.size(), "a cancelled split changes nothing");
        assertFalse(ed.canUndo());
    }
}
