// The CLI's memory allocator settings: big buffers on transparent huge pages
// and kept for reuse instead of unmapped (see allocator_tuning.cpp for why).
#pragma once

namespace tomodem::cli {

// Called first in main(): unless the user set GLIBC_TUNABLES (or
// TOMODEM_MALLOC_TUNING=0), re-executes the program with glibc's malloc
// tunables set; in the re-executed process it removes them from the
// environment again, so programs the CLI starts see the user's environment.
// Returns normally when no re-execution is needed or possible.
void tune_allocator(char** argv);

}  // namespace tomodem::cli
