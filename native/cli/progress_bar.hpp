// The CLI's progress bar: draws a ProgressCallback on stderr when stderr is a
// terminal (redrawn in place at most 10 times a second), prints nothing
// otherwise so logs stay clean.
#pragma once

#include "tomodem/progress.hpp"

namespace tomodem::cli {

// A callback that draws "stage [#####.....]  42%" on stderr; never cancels.
ProgressCallback terminal_progress();

}  // namespace tomodem::cli
