// Files of the contract: bead CSV, container JSON, scene JSON (CONTRACT.md).
// Readers check everything and throw InvalidInput naming the file, line and
// value; writers go through a temporary file renamed on success.
#pragma once

#include <functional>
#include <ostream>
#include <string>

#include "tomodem/beads.hpp"
#include "tomodem/container.hpp"

namespace tomodem {

// Which optional columns a writer includes. By default each appears only
// when some bead uses it; a simulation writes its state columns always
// (CONTRACT.md: velocities and `fixed` are what a simulation writes back).
struct BeadCsvColumns {
    bool motion = false;  // vx_um_s..wz_rad_s even when all are zero
    bool fixed = false;   // fixed even when no bead is fixed
};

BeadList read_beads_csv(const std::string& path);
// Parses CSV text; `name` is used in messages ("beads.csv line 12: ...").
BeadList parse_beads_csv(const std::string& text, const std::string& name);
void write_beads_csv(const std::string& path, const BeadList& beads, const BeadCsvColumns& columns = {});
std::string format_beads_csv(const BeadList& beads, const BeadCsvColumns& columns = {});

Container read_container_json(const std::string& path);
Container parse_container_json(const std::string& text, const std::string& name);
void write_container_json(const std::string& path, const Container& c);
std::string format_container_json(const Container& c);

// Writes a file atomically: content goes to "<path>.partial.<pid>" which is
// renamed to path only once complete. Throws IoError naming the path.
void write_file_atomic(const std::string& path, const std::string& content);
// Same, streaming: fill() writes to the stream.
void write_file_atomic(const std::string& path, const std::function<void(std::ostream&)>& fill);

std::string read_text_file(const std::string& path);

}  // namespace tomodem
