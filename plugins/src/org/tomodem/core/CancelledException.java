package org.tomodem.core;

/** Long native work stopped because its {@link ProgressListener} returned false. */
public class CancelledException extends RuntimeException {
    private static final long serialVersionUID = 1L;

    public CancelledException(String message) {
        super(message);
    }
}
