// The CLI's progress bar: draws a ProgressCallback on stderr when stderr is a
// terminal (redrawn in place at most 10 times a second), prints nothing
// otherwise so logs stay clean.
#pragma once

#include "tomodem/progress.hpp"

namespace tomodem::cli {

// The progress callback a command reports to: the one set for this thread by
// set_command_progress() (the JNI bridge sets ImageJ's), else one that draws
// "stage [#####.....]  42%" on stderr when it is a terminal.
ProgressCallback terminal_progress();

// Sets (or, with an empty callback, clears) this thread's command progress.
void set_command_progress(ProgressCallback cb);

}  // namespace tomodem::cli
