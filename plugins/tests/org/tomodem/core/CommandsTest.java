package org.tomodem.core;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertThrows;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.io.IOException;
import java.nio.charset.StandardCharsets;
import java.nio.file.Files;
import java.nio.file.Path;
import java.util.ArrayList;
import java.util.Arrays;
import java.util.List;
import java.util.Map;

import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;

/**
 * The CLI's commands run in-process through JNI (org.tomodem.core.Commands): the same
 * results as the command line, the core's errors as Java exceptions with its message, and
 * progress reaching the listener, which is cleared afterwards (issue 8).
 */
class CommandsTest {
    @TempDir
    Path dir;

    private Path write(String name, String text) throws IOException {
        Path p = dir.resolve(name);
        Files.write(p, text.getBytes(StandardCharsets.UTF_8));
        return p;
    }

    @Test
    void theNativeCoreListsItsCommands() {
        List<String> names = Commands.names();
        assertTrue(names.contains("compare") && names.contains("segment") && names.contains("fit-container"),
                names.toString());
        assertTrue(Commands.usage("compare").startsWith("usage: tomodem compare"), Commands.usage("compare"));
    }

    @Test
    void compareRunsInProcessAndWritesTheContractJson() throws IOException {
        Path ref = write("ref.csv", "id,x_um,y_um,z_um,r_um,status\n1,0,0,0,10,auto\n2,100,0,0,10,auto\n");
        Path other = write("other.csv", "id,x_um,y_um,z_um,r_um,status\n1,3,4,0,10,auto\n2,100,0,0,10,auto\n");
        Path json = dir.resolve("out/compare.json");
        List<String> stages = new ArrayList<>();
        Analysis.compare(ref.toString(), other.toString(), "id", json.toString(), "", (f, s) -> stages.add(s) || true);
        Map<String, Object> o = Json.object(new String(Files.readAllBytes(json), StandardCharsets.UTF_8), json.toString());
        assertEquals(2.0, Json.number(o, "matched", "c"), 0);
        assertEquals(5.0, Json.number(o, "eta_um", "c"), 1e-9);  // sqrt(3^2 + 4^2 + 0)
        assertEquals(5.0, Json.number(o, "max_displacement_um", "c"), 1e-9);
        assertTrue(stages.isEmpty() || stages.contains("compare"), stages.toString());
    }

    @Test
    void badDataArrivesAsIllegalArgumentExceptionWithTheCoresMessage() throws IOException {
        Path bad = write("bad.csv", "id,x_um,y_um,z_um,r_um,status\n1,0,0,0,10,auto\n1,5,0,0,10,auto\n");
        IllegalArgumentException e = assertThrows(IllegalArgumentException.class,
                () -> Commands.run("compare", Arrays.asList(bad.toString(), bad.toString()), null));
        assertTrue(e.getMessage().contains("bad.csv line 3") && e.getMessage().contains("duplicate"), e.getMessage());
        e = assertThrows(IllegalArgumentException.class,
                () -> Commands.run("compare", Arrays.asList(bad.toString(), bad.toString(), "--no-such-option"), null));
        assertTrue(e.getMessage().contains("no-such-option"), e.getMessage());
        // The JVM and the library carry on.
        assertTrue(Commands.names().contains("compare"));
    }

    @Test
    void anUnknownCommandIsRefusedBeforeTheNativeCall() {
        IllegalStateException e = assertThrows(IllegalStateException.class,
                () -> Commands.run("no-such-command", Arrays.asList("x"), null));
        assertTrue(e.getMessage().contains("no 'no-such-command' command"), e.getMessage());
        assertThrows(IllegalArgumentException.class, () -> Commands.run("compare", Arrays.asList("a", null), null));
    }

    @Test
    void aListenerThatCancelsStopsTheCommandAndTheNextRunReportsNothingToIt() throws IOException {
        StringBuilder csv = new StringBuilder("id,x_um,y_um,z_um,r_um,status\n");
        for (int i = 1; i <= 400; i++) csv.append(i).append(',').append(30 * (i % 20)).append(',').append(30 * (i / 20)).append(",0,10,auto\n");
        Path a = write("a.csv", csv.toString());
        int[] calls = {0};
        ProgressListener cancel = (f, s) -> {
            calls[0]++;
            return false;
        };
        boolean cancelled = false;
        try {
            Commands.run("compare", Arrays.asList(a.toString(), a.toString(), "--json", dir.resolve("c.json").toString()), cancel);
        } catch (CancelledException expected) {
            cancelled = true;
        }
        assertEquals(calls[0] > 0, cancelled, "a listener that returned false must cancel the command");
        int before = calls[0];
        Commands.run("compare", Arrays.asList(a.toString(), a.toString(), "--json", dir.resolve("d.json").toString()), null);
        assertEquals(before, calls[0], "the listener of the last call was cleared");
        assertTrue(Files.exists(dir.resolve("d.json")));
    }
}
