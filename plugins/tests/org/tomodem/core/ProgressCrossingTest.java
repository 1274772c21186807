package org.tomodem.core;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertSame;
import static org.junit.jupiter.api.Assertions.assertThrows;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.util.ArrayList;
import java.util.List;

import org.junit.jupiter.api.Test;

/**
 * The native progress callback reaches a Java ProgressListener, and a listener that returns
 * false cancels the native work (issue 2, item 6).
 */
class ProgressCrossingTest {
    private static final class Recorder implements ProgressListener {
        final List<Double> fractions = new ArrayList<>();
        final List<String> stages = new ArrayList<>();
        final double cancelAt;

        Recorder(double cancelAt) {
            this.cancelAt = cancelAt;
        }

        @Override
        public boolean progress(double fraction, String stage) {
            fractions.add(fraction);
            stages.add(stage);
            return fraction < cancelAt;
        }
    }

    @Test
    void listenerSeesEveryStageFromZeroToOneAndThinned() {
        Recorder r = new Recorder(2.0);
        assertEquals(100000, NativeDiagnostics.countSteps(100000, "distance map", r));
        assertEquals(0.0, r.fractions.get(0), 0.0);
        assertEquals(1.0, r.fractions.get(r.fractions.size() - 1), 0.0);
        for (int i = 1; i < r.fractions.size(); i++) {
            assertTrue(r.fractions.get(i) >= r.fractions.get(i - 1), "fractions must not go back");
        }
        // 100000 reports are thinned to about one per 1/1000 of progress.
        assertTrue(r.fractions.size() >= 900 && r.fractions.size() <= 1002, "calls: " + r.fractions.size());
        for (String s : r.stages) assertEquals("distance map", s);
    }

    @Test
    void returningFalseCancelsTheNativeWork() {
        Recorder r = new Recorder(0.5);
        CancelledException e = assertThrows(CancelledException.class,
                () -> NativeDiagnostics.countSteps(1000, "settle", r));
        assertTrue(e.getMessage().contains("settle"), e.getMessage());
        // The call that returned false is the last one: the first at or past 0.5.
        int n = r.fractions.size();
        assertTrue(r.fractions.get(n - 1) >= 0.5 && r.fractions.get(n - 1) < 0.503, "last " + r.fractions.get(n - 1));
        for (int i = 0; i < n - 1; i++) assertTrue(r.fractions.get(i) < 0.5);
        assertEquals(TomoDEM.version(), TomoDEM.version());
    }

    @Test
    void anExceptionInTheListenerPassesThroughUnchanged() {
        final IllegalStateException boom = new IllegalStateException("listener failed");
        IllegalStateException e = assertThrows(IllegalStateException.class,
                () -> NativeDiagnostics.countSteps(50, "watershed", (f, s) -> {
                    if (f > 0.2) throw boom;
                    return true;
                }));
        assertSame(boom, e);
        assertEquals(7, NativeDiagnostics.countSteps(7, "after", null));
    }

    @Test
    void noListenerMeansNoProgressAndNoCancel() {
        assertEquals(12345, NativeDiagnostics.countSteps(12345, "quiet", null));
        assertEquals(3, NativeDiagnostics.countSteps(3, "quiet", ProgressListener.NONE));
    }

    @Test
    void nonAsciiStageNamesArriveIntact() {
        Recorder r = new Recorder(2.0);
        NativeDiagnostics.countSteps(2, "d\u00e9tection \u00b5", r);
        assertEquals("d\u00e9tection \u00b5", r.stages.get(0));
    }
}
