// terminal.h: the loops that feed a Repl its lines: one for a person at a
// terminal (libedit: line editing, persistent history, completion) and one
// for piped input (no prompts, no colours, one answer per query).
#pragma once

#include "repl/repl.h"

#include <cstdio>
#include <string>

namespace csgc::repl {

// $CSGC_HISTORY, else ~/.csgc_history; empty when neither can be formed.
std::string defaultHistoryPath();

// Reads lines from the terminal until :quit or Ctrl-D, prompting with the
// session's prompt, and keeps the history file. Returns the exit status (0).
int runInteractive(Repl &repl, const std::string &historyPath);

// Reads lines from `in` (driver::LineReader) until :quit or end of input.
// Returns 1 if any statement, query or command failed, else 0.
int runStream(Repl &repl, std::FILE *in);

} // namespace csgc::repl
