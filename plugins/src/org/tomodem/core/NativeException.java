package org.tomodem.core;

/**
 * A failure of the native core that is not the caller's bad input: a file that cannot be read
 * or written, a method that did not converge, a step that needs more memory than there is, or
 * an internal error. The message is the core's one-line message (it names the file, value or
 * option); {@link #getKind()} says which C++ exception it was.
 */
public class NativeException extends RuntimeException {
    private static final long serialVersionUID = 1L;

    /** tomodem::IoError: a file could not be read or written. */
    public static final String IO = "io";
    /** tomodem::NotConverged: an iterative method missed its tolerance. */
    public static final String NOT_CONVERGED = "not_converged";
    /** tomodem::ResourceLimit: a step would need more memory than the machine has. */
    public static final String RESOURCE_LIMIT = "resource_limit";
    /** Any other tomodem::Error (for example a failed internal Eigen check). */
    public static final String ERROR = "error";
    /** A C++ exception that is not TomoDEM's own (std::exception or worse). */
    public static final String INTERNAL = "internal";

    private final String kind;

    public NativeException(String kind, String message) {
        super(message);
        this.kind = kind;
    }

    /** One of IO, NOT_CONVERGED, RESOURCE_LIMIT, ERROR, INTERNAL. */
    public String getKind() {
        return kind;
    }
}
