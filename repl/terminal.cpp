// terminal.cpp: libedit's readline interface around a Repl.
#include "repl/terminal.h"

#include "driver/query_line.h"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>

#include <editline/readline.h>

namespace csgc::repl {
namespace {

// readline's completion hooks are plain functions: they reach the session
// through this pointer, set only while runInteractive runs.
Repl *activeRepl = nullptr;
std::vector<std::string> pendingMatches;
size_t nextMatch = 0;

char *matchGenerator(const char *text, int state) {
  if (state == 0) {
    nextMatch = 0;
    std::string before(rl_line_buffer ? rl_line_buffer : "");
    size_t wordLen = std::strlen(text);
    before = before.size() >= wordLen ? before.substr(0, before.size() - wordLen) : std::string();
    // rl_point would be exact, but the word before the cursor is what libedit hands us.
    pendingMatches = activeRepl ? activeRepl->completions(before, text) : std::vector<std::string>{};
  }
  if (nextMatch >= pendingMatches.size())
    return nullptr;
  return strdup(pendingMatches[nextMatch++].c_str());
}

char **completeWord(const char *text, int start, int end) {
  std::string line(rl_line_buffer ? rl_line_buffer : "");
  std::string before = line.substr(0, std::min<size_t>(static_cast<size_t>(start), line.size()));
  // File arguments fall back to readline's own file name completion.
  if (before.rfind(":load ", 0) == 0 || before.rfind(":save ", 0) == 0 || before.rfind(":render ", 0) == 0)
    return nullptr;
  rl_attempted_completion_over = 1;
  return rl_completion_matches(text, matchGenerator);
}

// Identifier characters and ':' (commands) make up a word; everything else
// separates words.
char wordBreaks[] = " \t\n\"\\'`@><=;|&{}()[],+-*/%!?#";

} // namespace

std::string defaultHistoryPath() {
  if (const char *path = std::getenv("CSGC_HISTORY"))
    return path;
  if (const char *home = std::getenv("HOME"))
    return std::string(home) + "/.csgc_history";
  return {};
}

int runInteractive(Repl &repl, const std::string &historyPath) {
  activeRepl = &repl;
  rl_readline_name = const_cast<char *>("csgc");
  rl_attempted_completion_function = completeWord;
  rl_basic_word_break_characters = wordBreaks;
  using_history();
  stifle_history(2000);
  if (!historyPath.empty())
    read_history(historyPath.c_str());

  while (true) {
    std::cout.flush();
    std::cerr.flush();
    char *raw = readline(repl.prompt());
    if (!raw) { // Ctrl-D
      std::cout << "\n";
      repl.finishInput();
      break;
    }
    std::string line(raw);
    std::free(raw);
    if (line.find_first_not_of(" \t") != std::string::npos) {
      add_history(line.c_str());
      if (!historyPath.empty())
        write_history(historyPath.c_str());
    }
    if (!repl.handleLine(line))
      break;
  }
  std::cout.flush();
  activeRepl = nullptr;
  return 0;
}

int runStream(Repl &repl, std::FILE *in) {
  std::string line;
  bool more = true;
  driver::LineReader lines(in);
  while (more && lines.next(line))
    more = repl.handleLine(line);
  if (more)
    repl.finishInput();
  std::cout.flush();
  return repl.anyFailed() ? 1 : 0;
}

} // namespace csgc::repl
