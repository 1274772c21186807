package org.tomodem.testing;

import ij.plugin.PlugIn;

/**
 * A plugin that throws, for the macro tests only (it lives in a test jar in a test ImageJ
 * folder, never in TomoDEM_.jar): ImageJ's own -batch exits 0 after this, `./tomodem macro` must
 * not.
 */
public class ThrowingPlugin implements PlugIn {
    @Override
    public void run(String arg) {
        throw new IllegalStateException("thrown on purpose by the macro tests");
    }
}
