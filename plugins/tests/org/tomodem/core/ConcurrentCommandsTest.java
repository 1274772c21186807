package org.tomodem.core;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.io.IOException;
import java.nio.file.Files;
import java.nio.file.Path;
import java.util.ArrayList;
import java.util.Arrays;
import java.util.Collections;
import java.util.List;
import java.util.concurrent.Callable;
import java.util.concurrent.CyclicBarrier;
import java.util.concurrent.ExecutionException;
import java.util.concurrent.ExecutorService;
import java.util.concurrent.Executors;
import java.util.concurrent.Future;
import java.util.concurrent.TimeUnit;

import org.junit.jupiter.api.AfterAll;
import org.junit.jupiter.api.BeforeAll;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;

/**
 * Two ImageJ commands at once in one JVM (issue 10, item 6): Segment Beads and Fit Container
 * on two different tomographs in two threads give the bytes they give one after the other,
 * and each thread's progress listener hears only its own command, from its own thread (the
 * native progress override is per thread: native/cli/progress_bar.cpp). Two commands writing
 * one output folder at once never mix their files: the second is refused by the folder lock
 * naming the first, or, if they did not overlap, the folder is one run's output.
 */
class ConcurrentCommandsTest {
    @TempDir
    static Path dir;

    static Path[] tomogram = new Path[2];
    static byte[][] beadsSequential = new byte[2][];
    static byte[][] containerSequential = new byte[2][];
    static ExecutorService pool;

    /** Records every call: the thread it came from and the stage. */
    static final class Recorder implements ProgressListener {
        final List<Thread> threads = Collections.synchronizedList(new ArrayList<Thread>());
        final List<String> stages = Collections.synchronizedList(new ArrayList<String>());

        @Override
        public boolean progress(double fraction, String stage) {
            threads.add(Thread.currentThread());
            stages.add(stage);
            return true;
        }
    }

    @BeforeAll
    static void twoPhantomsSegmentedOneAfterTheOther() throws IOException {
        pool = Executors.newFixedThreadPool(2);
        for (int s = 0; s < 2; s++) {
            Path ph = dir.resolve("ph" + (s + 1));
            Phantom.generate("tiny", s + 1, ph.toString(), Double.NaN, false, null);
            tomogram[s] = ph.resolve("tomogram.tif");
            Path beads = dir.resolve("sequential" + s + ".csv");
            Path container = dir.resolve("sequential" + s + ".json");
            segmentAndFit(s, beads, container, null);
            beadsSequential[s] = Files.readAllBytes(beads);
            containerSequential[s] = Files.readAllBytes(container);
        }
    }

    @AfterAll
    static void stopPool() {
        pool.shutdownNow();
    }

    static String text(byte[] b) {
        return new String(b, java.nio.charset.StandardCharsets.UTF_8);
    }

    static String withoutSource(byte[] json) {
        String t = text(json);
        String stripped = t.replaceFirst("\"beads_csv\": \"[^\"]*\",", "");
        assertTrue(stripped.length() < t.length(), "no beads_csv key in " + t);
        return stripped;
    }

    static void segmentAndFit(int s, Path beads, Path container, ProgressListener p) {
        Segmentation.Options o = new Segmentation.Options();
        o.threads = 1;  // the two calls share the machine's cores; the result does not depend on it
        Segmentation.segment(tomogram[s].toString(), beads.toString(), o, p);
        ContainerFit.fit(beads.toString(), container.toString(), "", Double.NaN, p);
    }

    @Test
    void segmentAndFitInTwoThreadsGiveTheSequentialResults() throws Exception {
        for (int round = 0; round < 2; round++) {
            final int r = round;
            final CyclicBarrier start = new CyclicBarrier(2);
            final Recorder[] rec = {new Recorder(), new Recorder()};
            final Thread[] worker = new Thread[2];
            List<Future<Void>> runs = new ArrayList<Future<Void>>();
            for (int s = 0; s < 2; s++) {
                final int k = s;
                runs.add(pool.submit(new Callable<Void>() {
                    @Override
                    public Void call() throws Exception {
                        worker[k] = Thread.currentThread();
                        start.await(60, TimeUnit.SECONDS);
                        segmentAndFit(k, dir.resolve("concurrent" + r + "_" + k + ".csv"),
                                dir.resolve("concurrent" + r + "_" + k + ".json"), rec[k]);
                        return null;
                    }
                }));
            }
            for (Future<Void> f : runs) f.get(300, TimeUnit.SECONDS);
            for (int s = 0; s < 2; s++) {
                assertEquals(text(beadsSequential[s]), text(Files.readAllBytes(dir.resolve("concurrent" + r + "_" + s + ".csv"))),
                        "round " + r + ": beads of tomograph " + s + " differ from the sequential run");
                // The container names its bead list ("beads_csv"), which differs by design.
                assertEquals(withoutSource(containerSequential[s]),
                        withoutSource(Files.readAllBytes(dir.resolve("concurrent" + r + "_" + s + ".json"))),
                        "round " + r + ": container of tomograph " + s + " differs from the sequential run");
                assertFalse(rec[s].stages.isEmpty(), "listener " + s + " heard nothing");
                for (Thread t : rec[s].threads) {
                    assertEquals(worker[s], t, "listener " + s + " was called from another thread");
                }
            }
        }
    }

    @Test
    void twoPhantomsIntoOneFolderNeverMixTheirFiles() throws Exception {
        byte[][] tif = new byte[2][], truth = new byte[2][];
        for (int s = 0; s < 2; s++) {
            tif[s] = Files.readAllBytes(tomogram[s]);
            truth[s] = Files.readAllBytes(tomogram[s].resolveSibling("truth.csv"));
        }
        int refused = 0;
        for (int round = 0; round < 3; round++) {
            final Path twin = dir.resolve("twin" + round);
            final CyclicBarrier start = new CyclicBarrier(2);
            List<Future<Void>> runs = new ArrayList<Future<Void>>();
            for (int s = 0; s < 2; s++) {
                final long seed = s + 1;
                runs.add(pool.submit(new Callable<Void>() {
                    @Override
                    public Void call() throws Exception {
                        start.await(60, TimeUnit.SECONDS);
                        Phantom.generate("tiny", seed, twin.toString(), Double.NaN, false, null);
                        return null;
                    }
                }));
            }
            int ok = 0;
            for (Future<Void> f : runs) {
                try {
                    f.get(300, TimeUnit.SECONDS);
                    ok++;
                } catch (ExecutionException e) {
                    Throwable c = e.getCause();
                    assertTrue(c instanceof NativeException && c.getMessage().contains("in use by another TomoDEM run (pid "),
                            "a run into a busy folder must be refused by its lock, got " + c);
                    refused++;
                }
            }
            assertTrue(ok >= 1, "round " + round + ": both runs failed");
            byte[] t = Files.readAllBytes(twin.resolve("tomogram.tif"));
            byte[] c = Files.readAllBytes(twin.resolve("truth.csv"));
            boolean one = (Arrays.equals(t, tif[0]) && Arrays.equals(c, truth[0]))
                    || (Arrays.equals(t, tif[1]) && Arrays.equals(c, truth[1]));
            assertTrue(one, "round " + round + ": the folder holds files of two runs, or a corrupt one");
            assertFalse(Files.exists(twin.resolve(".tomodem.lock")), "the lock file outlived the runs");
        }
        System.out.println("concurrent phantoms into one folder: " + refused + " of 6 runs refused");
    }
}
