// Progress reports on stderr, never on stdout: silent under -q; a line redrawn in place with
// '\r' only when stderr is a terminal, one plain line per update otherwise (logs, pipes).
#pragma once

#include <string>

namespace ovm {

void set_quiet(bool quiet);
bool quiet();

void progress_note(const std::string& line);    // a line of its own
void progress_redraw(const std::string& line);  // replaces the previous redrawn line
void progress_done();                           // ends a run of redrawn lines

}  // namespace ovm
