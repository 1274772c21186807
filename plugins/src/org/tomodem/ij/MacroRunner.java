package org.tomodem.ij;

import ij.IJ;
import ij.ImageJ;
import ij.Macro;
import ij.macro.Interpreter;

import java.awt.AWTEvent;
import java.awt.Component;
import java.awt.Container;
import java.awt.Dialog;
import java.awt.Label;
import java.awt.TextComponent;
import java.awt.Toolkit;
import java.awt.Window;
import java.awt.event.AWTEventListener;
import java.awt.event.HierarchyEvent;
import java.awt.event.WindowEvent;
import java.io.File;
import java.io.IOException;
import java.io.PrintWriter;
import java.io.StringWriter;
import java.lang.reflect.Field;
import java.nio.charset.StandardCharsets;
import java.nio.file.Files;

/**
 * Runs one ImageJ macro with the TomoDEM plugins and exits 0 only if it ran to its end without
 * error: the batch runner behind {@code ./tomodem macro FILE.ijm [ARG]}.
 *
 * <p>ImageJ's own {@code -batch} returns 0 after a plugin exception or {@code exit("msg")}, and
 * hangs forever behind an invisible modal dialog after a macro error, an unknown command or
 * IJ.error (TOOLCHAIN.md). Here, under a (virtual) screen, ImageJ is started without showing
 * its window so plugins.config menus are installed from {@code -Dplugins.dir}, and every way a
 * macro can fail ends the process with status 1 and the message on stderr:
 * <ul>
 *   <li>any dialog that opens (a macro error, IJ.error, an unknown command, exit("msg"), a
 *       command missing its options): no person is there to answer it;
 *   <li>an exception in a plugin (ImageJ's "Exception" window or exception handler) or in
 *       any thread, and ImageJ's out-of-memory note in the Log;
 *   <li>the interpreter reporting an error.
 * </ul>
 * What the macro printed to the Log goes to stdout. Status 2: bad usage or unreadable file.
 * The caller sets the time limit ({@code timeout} in ./tomodem).
 */
public final class MacroRunner {
    private static final Object lock = new Object();
    private static String failure;
    /** Set when a failure is known but its message is still being read (exception window). */
    private static volatile boolean failing;
    private static volatile Interpreter interpreter;
    private static final Object reportLock = new Object();
    private static boolean reported;
    private static String macroName = "";

    private MacroRunner() {}

    public static void main(String[] args) {
        if (args.length < 1 || args.length > 2) {
            System.err.println("usage: java -Dplugins.dir=DIR -cp ij.jar:TomoDEM_.jar "
                    + "org.tomodem.ij.MacroRunner FILE.ijm [ARG]");
            halt(2);
        }
        File file = new File(args[0]);
        String code;
        try {
            code = new String(Files.readAllBytes(file.toPath()), StandardCharsets.UTF_8);
        } catch (IOException e) {
            System.err.println("macro: cannot read " + file + ": " + e.getMessage());
            halt(2);
            return;
        }
        String arg = args.length > 1 ? args[1] : "";
        int status = run(file.getName(), code, arg);
        halt(status);
    }

    /** Runs the macro and returns the exit status (0 success, 1 failure). */
    static int run(String name, final String code, final String arg) {
        macroName = name;
        Toolkit.getDefaultToolkit().addAWTEventListener(new WindowWatcher(),
                AWTEvent.WINDOW_EVENT_MASK | AWTEvent.HIERARCHY_EVENT_MASK);
        new ImageJ(ImageJ.NO_SHOW);
        // After ImageJ starts: its constructor installs handlers of its own.
        Thread.setDefaultUncaughtExceptionHandler(new Thread.UncaughtExceptionHandler() {
            @Override
            public void uncaughtException(Thread t, Throwable e) {
                fail("uncaught exception in thread " + t.getName() + ": " + stackTrace(e));
            }
        });
        IJ.setExceptionHandler(new IJ.ExceptionHandler() {
            @Override
            public void handle(Throwable e) {
                fail("exception in a plugin: " + stackTrace(e));
            }
        });
        final Interpreter interp = new Interpreter();
        interpreter = interp;
        final String[] result = new String[1];
        // "Run$_" marks a thread whose GenericDialogs read macro options (ij.Macro).
        Thread runner = new Thread(new Runnable() {
            @Override
            public void run() {
                try {
                    result[0] = interp.run(code, arg);
                } catch (RuntimeException e) {
                    // exit() without a message ends a macro early by throwing "Macro canceled";
                    // every failing way to end one (exit("msg"), errors) also opens a dialog.
                    if (!Macro.MACRO_CANCELED.equals(e.getMessage())) throw e;
                }
            }
        }, "Run$_macro " + name);
        runner.start();
        while (runner.isAlive() && failure() == null) {
            try {
                runner.join(50);
            } catch (InterruptedException e) {
                fail("interrupted");
            }
        }
        // An exception window was seen: the macro was stopped, its text is on its way.
        for (int i = 0; i < 60 && failing && failure() == null; i++) sleep(50);
        if (failure() == null && interp.wasError()) {
            String m = interp.getErrorMessage();
            fail("macro error" + (m == null ? "" : ": " + m));
        }
        if (failure() == null && "[aborted]".equals(result[0])) fail("the macro was aborted");
        String log = IJ.getLog();
        // IJ.outOfMemory only writes to the Log, and the macro goes on.
        if (failure() == null && log != null && log.contains("<Out of memory>")) {
            fail("ImageJ ran out of memory (see the log above)");
        }
        return report();
    }

    /**
     * Prints the Log on stdout and the failure, if any, on stderr, once; returns the exit status.
     * A failure seen by the window watcher is reported from a thread of its own, since the
     * thread that would report it may be the one held by the dialog (an error while ImageJ
     * starts holds the main thread inside {@code new ImageJ()}).
     */
    private static int report() {
        synchronized (reportLock) {
            if (reported) return failure() == null ? 0 : 1;
            reported = true;
            String log = logWithin(2000);
            if (log != null && !log.isEmpty()) {
                System.out.print(log.endsWith("\n") ? log : log + "\n");
                System.out.flush();
            }
            String f = failure();
            if (f == null) return 0;
            System.err.println("macro " + macroName + " failed: " + f);
            return 1;
        }
    }

    // The Log's text, unless taking IJ's lock takes longer than ms (a thread stuck in IJ.log).
    private static String logWithin(long ms) {
        final String[] log = new String[1];
        Thread t = new Thread(new Runnable() {
            @Override
            public void run() {
                log[0] = IJ.getLog();
            }
        }, "MacroRunner log");
        t.setDaemon(true);
        t.start();
        try {
            t.join(ms);
        } catch (InterruptedException e) {
            Thread.currentThread().interrupt();
        }
        return log[0];
    }

    private static void sleep(long ms) {
        try {
            Thread.sleep(ms);
        } catch (InterruptedException e) {
            Thread.currentThread().interrupt();
        }
    }

    static void fail(String message) {
        synchronized (lock) {
            if (failure != null) return;
            failure = message;
        }
        Thread t = new Thread(new Runnable() {
            @Override
            public void run() {
                halt(report());
            }
        }, "MacroRunner failure");
        t.start();
    }

    static String failure() {
        synchronized (lock) {
            return failure;
        }
    }

    private static void halt(int status) {
        System.out.flush();
        System.err.flush();
        // halt, not exit: AWT and ImageJ threads, or a dialog's event loop, must not keep a
        // failed run alive. Nothing of ours needs a shutdown hook.
        Runtime.getRuntime().halt(status);
    }

    private static String stackTrace(Throwable e) {
        StringWriter w = new StringWriter();
        e.printStackTrace(new PrintWriter(w));
        return w.toString().trim();
    }

    /** Fails the run when a dialog or ImageJ's exception window opens, with its title and text. */
    private static final class WindowWatcher implements AWTEventListener {
        @Override
        public void eventDispatched(AWTEvent event) {
            // A window becoming visible is told to listeners at once, on the thread that shows
            // it (the macro's); WINDOW_OPENED comes later, through the event queue.
            if (event instanceof HierarchyEvent) {
                HierarchyEvent h = (HierarchyEvent) event;
                if ((h.getChangeFlags() & HierarchyEvent.SHOWING_CHANGED) != 0
                        && h.getComponent() instanceof ij.text.TextWindow && h.getComponent().isShowing()
                        && ((ij.text.TextWindow) h.getComponent()).getTitle().startsWith("Exception")) {
                    exceptionWindow((ij.text.TextWindow) h.getComponent());
                }
                return;
            }
            if (event.getID() != WindowEvent.WINDOW_OPENED) return;
            Window w = ((WindowEvent) event).getWindow();
            // ImageJ shows a plugin's exception in a text window titled "Exception"
            // (ij.Executer) instead of passing it to IJ.handleException.
            if (w instanceof ij.text.TextWindow && ((ij.text.TextWindow) w).getTitle().startsWith("Exception")) {
                exceptionWindow((ij.text.TextWindow) w);  // if the hierarchy event did not come
                return;
            }
            if (!(w instanceof Dialog)) return;
            Dialog d = (Dialog) w;
            StringBuilder text = new StringBuilder();
            collectText(d, text);
            // The title says what it was ("Macro Error", "Macro" for exit("msg"), the command
            // for IJ.error); a batch run fails on it rather than waiting for a click.
            fail("[" + d.getTitle() + "] " + text.toString().trim());
        }

        // Executer swallows the exception and the macro would go on: stop the macro at its next
        // statement now, then take the stack trace once the window has been filled in.
        private static void exceptionWindow(final ij.text.TextWindow w) {
            synchronized (lock) {
                if (failing) return;
                failing = true;
            }
            Interpreter running = interpreter;
            if (running != null) Interpreter.abort(running);
            Thread reader = new Thread(new Runnable() {
                @Override
                public void run() {
                    ij.text.TextPanel panel = w.getTextPanel();
                    for (int i = 0; i < 40 && panel.getLineCount() < 3; i++) sleep(50);
                    String text = panel.getText();
                    fail("exception in a plugin: " + (text == null ? "" : text.trim()));
                }
            }, "MacroRunner exception reader");
            reader.setDaemon(true);
            reader.start();
        }

        private static void collectText(Component c, StringBuilder out) {
            String s = null;
            if (c instanceof Label) s = ((Label) c).getText();
            else if (c instanceof TextComponent) s = ((TextComponent) c).getText();
            else if (c instanceof javax.swing.JLabel) s = ((javax.swing.JLabel) c).getText();
            else if (c instanceof javax.swing.text.JTextComponent) s = ((javax.swing.text.JTextComponent) c).getText();
            else if (c instanceof ij.gui.MultiLineLabel) s = multiLineText(c);
            if (s != null && !s.trim().isEmpty()) {
                if (out.length() > 0) out.append(' ');
                out.append(s.trim().replace('\n', ' '));
            }
            if (c instanceof Container) {
                for (Component child : ((Container) c).getComponents()) collectText(child, out);
            }
        }

        // MultiLineLabel keeps its text in a package-private field and offers no getter.
        private static String multiLineText(Component c) {
            try {
                Field f = ij.gui.MultiLineLabel.class.getDeclaredField("lines");
                f.setAccessible(true);
                String[] lines = (String[]) f.get(c);
                return lines == null ? null : String.join(" ", lines);
            } catch (ReflectiveOperationException | RuntimeException e) {
                return "(text unreadable)";
            }
        }
    }
}
