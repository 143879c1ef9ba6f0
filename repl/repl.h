// repl.h: an interactive session that builds a scene statement by statement
// and answers distance queries on it (`csgc repl`).
//
// The session is a line-at-a-time state machine with no terminal in it: it
// writes answers to `out` and diagnostics to `err`, both given by the caller,
// so tests drive it with string streams and the terminal loop (terminal.h)
// adds line editing, history and completion around it.
//
// Every statement typed is checked together with those accepted before it,
// as one "<repl>" buffer (see program.h), and is accepted only when the whole
// program then has no errors; the scene is then recompiled by the chosen
// engine. Errors never end the session or change the scene.
//
// The JIT takes far longer than a keystroke, so it runs tiered: a new scene
// is served at once by the interpreter while the JIT compiles it on a worker
// thread, and the first query that needs the scene's table (ray, all,
// bounds, :render) waits for the JIT and then uses it. Both compute the same
// function, so only timings can tell them apart.
#pragma once

#include "compiler/ir/backend.h"
#include "compiler/pipeline/pipeline.h"
#include "repl/program.h"

#include <cstdint>
#include <future>
#include <iosfwd>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace csgc::repl {

struct Options {
  bool interactive = false;    // a person at a terminal: confirmations read as sentences
  bool color = false;          // ANSI colours in diagnostics
  std::string engine = "jit";  // jit | interp
  std::string precision = "f64"; // f32 | f64
  int jitOptLevel = 1;           // LLVM optimization level of the REPL's JIT (0..3)
};

// Milliseconds spent by the last (re)compilation.
struct CompileTiming {
  double frontEndMs = 0; // parse, check, lower
  double interpMs = 0;   // building the interpreter that answers at once
  double jitMs = 0;      // the JIT, on its worker thread (0 until it is done)
};

class Repl {
public:
  Repl(std::ostream &out, std::ostream &err, Options options = {});
  ~Repl();
  Repl(const Repl &) = delete;
  Repl &operator=(const Repl &) = delete;

  // One line of input, without its newline. Returns false once the session
  // should end (`:quit`).
  bool handleLine(const std::string &line);
  // The end of the input: an unfinished statement is checked as it stands
  // (and so reported).
  void finishInput();

  // `:load FILE`, also used for `csgc repl FILE`. False (and reported) when
  // the file cannot be read or does not fit the session's program.
  // `argCol` is the column of FILE on the session line (0: not typed).
  bool loadFile(const std::string &path, size_t argCol = 0);

  // "csg> ", or "...> " while a statement is unfinished.
  const char *prompt() const { return pending_.empty() ? "csg> " : "...> "; }
  bool continuing() const { return !pending_.empty(); }
  bool anyFailed() const { return failed_; }
  bool quitRequested() const { return quit_; }
  uint32_t sessionLine() const { return line_; }

  // Words that complete `word`, the word under the cursor; `before` is the
  // line's text before it (it decides between commands, queries, command
  // arguments and names inside a statement).
  std::vector<std::string> completions(std::string_view before, std::string_view word) const;

  const Program &program() const { return program_; }
  const ir::Scene *scene() const;
  // The table queries use: waits for the JIT when it is the engine and is
  // still compiling the current scene.
  const csgc_scene *table();
  // The backend now installed ("jit" or "interpreter"), without waiting.
  const char *backendName() const;
  CompileTiming lastCompileTiming() const { return timing_; }

private:
  struct Query;
  void handleCommand(const std::string &line);
  bool handleQuery(const std::string &line);
  template <class T> void answerQuery(const std::string &word, std::string_view args, size_t argsCol);
  bool submit(const Entry &entry, bool showEntryWarnings);
  // Compiles the accepted program (after :undo, :reset, :engine); it was
  // accepted before, so a failure here is an internal error.
  void recompile();
  void install(std::shared_ptr<const Compilation> c, double frontEndMs);
  // The interpreter now, and the JIT started on its worker when wanted.
  void makeBackend();
  void startJit();
  // Takes a finished JIT result (installs it when it is still for the
  // current scene) and starts the next compile a newer scene needs; with
  // `wait`, until the current scene's JIT is installed or has failed.
  void pollJit(bool wait);
  void renderCommand(std::string_view args, size_t argsCol);
  void saveCommand(const std::string &path, size_t argsCol);
  void listCommand();
  void help();

  // Reports a mistake on the current session line, with a caret under
  // columns [begin, end) (1-based).
  void lineError(size_t beginCol, size_t endCol, const std::string &message);
  void fail(const std::string &message); // a failed command with no position
  void note(const std::string &message);
  std::string leafLabel(int leaf) const;
  void reportTime(const char *what, double ms);

  std::ostream &out_;
  std::ostream &err_;
  Options opt_;
  Program program_;
  std::shared_ptr<const Compilation> compiled_; // of the accepted program
  std::unique_ptr<Backend> backend_;
  bool backendIsJit_ = false; // backend_ is the JIT of compiled_
  struct JitResult {
    std::unique_ptr<Backend> backend;
    std::string error;
    double ms = 0;
  };
  std::future<JitResult> jitJob_;               // at most one compile at a time
  std::shared_ptr<const Compilation> jitJobFor_; // what it compiles
  std::shared_ptr<const Compilation> jitFailedFor_;
  struct Engines; // interpreter and distance evaluators, made on demand
  std::unique_ptr<Engines> engines_;
  std::string pending_;   // an unfinished statement's lines
  uint32_t pendingLine_ = 0;
  std::string lineText_;  // the line being handled
  uint32_t line_ = 0;     // its session line
  bool failed_ = false, quit_ = false, timing_on_ = false;
  CompileTiming timing_;
};

} // namespace csgc::repl
