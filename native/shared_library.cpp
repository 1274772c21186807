// libtomodem.so is the whole core (every concern library linked whole); this
// translation unit only gives the shared library target a source of its own.
#include "tomodem/version.hpp"
