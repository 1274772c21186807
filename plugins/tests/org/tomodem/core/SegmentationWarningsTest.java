package org.tomodem.core;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.io.IOException;
import java.nio.file.Files;
import java.nio.file.Path;
import java.util.List;

import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;

/**
 * The report's warnings reach the Java side (Segment Beads logs them): the tiny phantom's
 * beads are about 5.5 voxels in radius, under the 8 voxels the chain needs at the
 * detection scale, so segmenting it must come back with that warning, and without a
 * report path the temporary report must not be left behind.
 */
class SegmentationWarningsTest {
    @TempDir
    Path dir;

    @Test
    void parsesTheWarningsArrayAndToleratesItsAbsence() {
        List<String> w = Segmentation.warnings("{\"warnings\": [\"a\", \"b c\"], \"counts\": {}}", "r.json");
        assertEquals(2, w.size());
        assertEquals("b c", w.get(1));
        assertTrue(Segmentation.warnings("{\"counts\": {}}", "r.json").isEmpty());
    }

    @Test
    void smallBeadsAtTheDetectionScaleComeBackAsAWarning() throws IOException {
        Path ph = dir.resolve("ph");
        Phantom.generate("tiny", 1, ph.toString(), Double.NaN, false, null);
        Path beads = dir.resolve("beads.csv");
        Path temp = Files.createDirectories(dir.resolve("temp"));
        Segmentation.Options o = new Segmentation.Options();
        o.noRefine = true;
        List<String> w = Segmentation.segmentAndWarn(ph.resolve("tomogram.tif").toString(), beads.toString(), o, null,
                temp);
        assertTrue(Files.size(beads) > 0);
        assertFalse(w.isEmpty(), "expected a small-radius warning for 5.5-voxel beads");
        assertTrue(String.join("\n", w).contains("voxel"), String.join("\n", w));
        assertEquals(0, countTempReports(temp), "the temporary report was left behind");
    }

    // in a folder of this test's own: the two JUnit runs of ctest share java.io.tmpdir
    private static long countTempReports(Path folder) throws IOException {
        try (java.util.stream.Stream<Path> s = Files.list(folder)) {
            return s.filter(p -> p.getFileName().toString().startsWith("tomodem-segment-")).count();
        }
    }
}
