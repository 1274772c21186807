package org.tomodem.ij;

import ij.plugin.PlugIn;

import java.io.IOException;
import java.io.UncheckedIOException;

/**
 * What every TomoDEM menu command shares: read the dialog (or the macro options), run the
 * step through the org.tomodem.core API with ImageJ's progress bar (Esc cancels), show the
 * results, remember the values; any failure of the step is one error dialog titled by the
 * command (a macro error in batch mode) and ImageJ carries on (CommandErrors).
 */
abstract class TomoDEMCommand implements PlugIn {
    /** The menu label without the dots, which is also the macro command name. */
    abstract String title();

    /** Adds the fields, in the order execute reads them. */
    abstract void fields(CommandDialog d);

    /** Runs the step and shows its results. */
    abstract void execute(CommandDialog d, ImageJProgress progress) throws IOException;

    @Override
    public void run(String arg) {
        CommandDialog d;
        try {
            d = new CommandDialog(title());
            fields(d);
            if (!d.show()) return;
        } catch (IllegalArgumentException e) {
            CommandErrors.report(title(), e);
            return;
        }
        ImageJProgress progress = new ImageJProgress(title());
        try {
            execute(d, progress);
            progress.done();
            d.remember();
        } catch (IOException | UncheckedIOException e) {
            CommandErrors.report(title(), new IllegalStateException(e.getMessage(), e));
        } catch (RuntimeException | UnsatisfiedLinkError | OutOfMemoryError e) {
            if (!CommandErrors.isReportable(e)) throw e;
            CommandErrors.report(title(), e);
        }
    }
}
