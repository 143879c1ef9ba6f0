// repl.cpp: the session state machine: statements, queries and commands.
#include "repl/repl.h"

#include "repl/continuation.h"
#include "repl/queries.h"

#include "compiler/interp/interp_backend.h"
#include "compiler/interp/interpreter.h"
#include "compiler/interp/sdf.h"
#include "compiler/jit/jit.h"
#include "compiler/parse/ast_dump.h"
#include "driver/query_line.h"
#include "driver/scene_view.h"
#include "render/cli.h"
#include "render/renderer.h"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <ostream>
#include <sys/stat.h>
#include <unistd.h>

namespace csgc::repl {
namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// strerror's text in the diagnostics' style (lowercase).
std::string systemError(int code) {
  std::string s = std::strerror(code);
  if (!s.empty())
    s[0] = static_cast<char>(std::tolower(static_cast<unsigned char>(s[0])));
  return s;
}

bool isBlank(char c) { return c == ' ' || c == '\t' || c == '\r'; }

std::string_view trim(std::string_view s) {
  while (!s.empty() && isBlank(s.front()))
    s.remove_prefix(1);
  while (!s.empty() && isBlank(s.back()))
    s.remove_suffix(1);
  return s;
}

// Splits "word rest": the first blank-delimited word, and the rest with the
// 1-based column where it starts in `line`.
struct Split {
  std::string word;
  std::string_view rest;
  size_t restCol = 1;
};

Split splitFirstWord(std::string_view line) {
  size_t i = 0;
  while (i < line.size() && isBlank(line[i]))
    ++i;
  size_t start = i;
  while (i < line.size() && !isBlank(line[i]))
    ++i;
  Split s;
  s.word = std::string(line.substr(start, i - start));
  while (i < line.size() && isBlank(line[i]))
    ++i;
  s.rest = trim(line.substr(i));
  s.restCol = i + 1;
  return s;
}

constexpr const char *kQueries[] = {"ray", "all", "inside", "dist", "bounds"};
constexpr const char *kCommands[] = {":help", ":quit", ":time", ":engine", ":precision", ":ast", ":ir",
                                     ":llvm", ":list", ":undo", ":reset", ":load", ":save", ":render"};
constexpr const char *kNodes[] = {"cube",      "sphere",   "cylinder",   "polyhedron", "plane",
                                  "cone",      "infinite_cylinder", "union", "intersection",
                                  "difference", "group",   "render",     "color",      "multmatrix",
                                  "translate", "rotate",   "scale",      "mirror"};
constexpr const char *kFunctions[] = {"sin",  "cos", "tan", "asin", "acos", "atan",  "atan2", "sqrt",
                                      "abs",  "min", "max", "pow",  "exp",  "ln",    "log",   "floor",
                                      "ceil", "round", "norm", "len", "concat", "true", "false", "undef"};

bool isQueryWord(const std::string &w) {
  return std::find_if(std::begin(kQueries), std::end(kQueries), [&](const char *q) { return w == q; }) !=
         std::end(kQueries);
}

} // namespace

// Everything that evaluates the scene outside the C ABI table, built the
// first time a query needs it and dropped whenever the scene changes.
struct Repl::Engines {
  explicit Engines(const ir::Scene &s) : scene(s) {}
  const ir::Scene &scene;
  std::optional<Interpreter<float>> interpF32;
  std::optional<Interpreter<double>> interpF64;
  std::optional<SdfEvaluator<float>> sdfF32;
  std::optional<SdfEvaluator<double>> sdfF64;

  template <class T> const Interpreter<T> &interp() {
    if constexpr (std::is_same_v<T, float>) {
      if (!interpF32)
        interpF32.emplace(scene);
      return *interpF32;
    } else {
      if (!interpF64)
        interpF64.emplace(scene);
      return *interpF64;
    }
  }
  template <class T> const SdfEvaluator<T> &sdf() {
    if constexpr (std::is_same_v<T, float>) {
      if (!sdfF32)
        sdfF32.emplace(scene);
      return *sdfF32;
    } else {
      if (!sdfF64)
        sdfF64.emplace(scene);
      return *sdfF64;
    }
  }
};

Repl::Repl(std::ostream &out, std::ostream &err, Options options)
    : out_(out), err_(err), opt_(std::move(options)) {
  recompile(); // the empty scene, so queries work before any statement
}

Repl::~Repl() = default;

const ir::Scene *Repl::scene() const {
  return compiled_ && compiled_->scene ? &*compiled_->scene : nullptr;
}

const csgc_scene *Repl::table() {
  pollJit(true);
  return backend_ ? &backend_->table() : nullptr;
}

const char *Repl::backendName() const { return backend_ ? backend_->name() : "none"; }

// --- input ------------------------------------------------------------------------

bool Repl::handleLine(const std::string &rawLine) {
  pollJit(false);
  ++line_;
  lineText_ = rawLine;
  if (!lineText_.empty() && lineText_.back() == '\r')
    lineText_.pop_back();
  const std::string &line = lineText_;

  if (pending_.empty()) {
    std::string_view t = trim(line);
    if (!t.empty() && t.front() == ':') {
      handleCommand(line);
      out_.flush();
      return !quit_;
    }
    if (handleQuery(line)) {
      out_.flush();
      return true;
    }
    pendingLine_ = line_;
    pending_ = line;
  } else {
    pending_ += '\n';
    pending_ += line;
  }

  Completeness state = statementCompleteness(pending_);
  // A blank line after an unterminated statement (all brackets closed) hands
  // it to the parser, so a forgotten ';' is reported instead of waiting.
  bool forced = state == Completeness::Unterminated && trim(line).empty();
  if (state == Completeness::Blank) {
    pending_.clear();
  } else if (state == Completeness::Complete || forced) {
    Entry e;
    e.line = pendingLine_;
    e.text = pending_;
    while (!e.text.empty() && (e.text.back() == '\n' || isBlank(e.text.back())))
      e.text.pop_back();
    pending_.clear();
    submit(e, true);
  }
  out_.flush();
  return true;
}

void Repl::finishInput() {
  if (pending_.empty())
    return;
  Entry e;
  e.line = pendingLine_;
  e.text = pending_;
  pending_.clear();
  submit(e, true);
}

// --- statements -------------------------------------------------------------------

bool Repl::submit(const Entry &entry, bool showEntryWarnings) {
  auto start = Clock::now();
  auto c = std::make_shared<Compilation>(std::make_shared<SourceBuffer>("<repl>", program_.bufferText(&entry)));
  compileSource(*c);
  double frontEndMs = msSince(start);

  // Errors anywhere (a new assignment can break an earlier statement), but
  // warnings only for the new entry: earlier ones were shown when accepted.
  std::string text;
  bool showPrevious = false;
  for (const Diagnostic &d : c->diags.diagnostics()) {
    bool show = false;
    if (d.severity == Severity::Note)
      show = showPrevious;
    else if (d.severity == Severity::Error)
      show = true;
    else
      show = showEntryWarnings && d.range.valid() && d.range.line >= entry.line && d.range.line <= entry.lastLine();
    showPrevious = show;
    if (show)
      text += c->diags.render(d, opt_.color);
  }
  err_ << text;
  if (c->diags.hasErrors() || !c->scene) {
    failed_ = true;
    err_.flush();
    return false;
  }
  program_.add(entry);
  install(std::move(c), frontEndMs);
  return true;
}

void Repl::recompile() {
  auto start = Clock::now();
  auto c = std::make_shared<Compilation>(std::make_shared<SourceBuffer>("<repl>", program_.bufferText()));
  compileSource(*c);
  if (c->diags.hasErrors() || !c->scene) {
    err_ << "<repl>: error: internal compiler error: the accepted statements no longer compile\n"
         << c->diags.render(opt_.color);
    failed_ = true;
    return;
  }
  install(std::move(c), msSince(start));
}

void Repl::install(std::shared_ptr<const Compilation> c, double frontEndMs) {
  // The old backend and evaluators may point into the old scene: drop them first.
  engines_.reset();
  backend_.reset();
  compiled_ = std::move(c);
  timing_.frontEndMs = frontEndMs;
  makeBackend();
  reportTime("compile", frontEndMs + timing_.interpMs);
}

void Repl::makeBackend() {
  auto start = Clock::now();
  engines_ = std::make_unique<Engines>(*compiled_->scene);
  backend_ = makeInterpreterBackend(*compiled_->scene);
  backendIsJit_ = false;
  timing_.interpMs = msSince(start);
  timing_.jitMs = 0;
  if (opt_.engine == "jit" && !jitJob_.valid())
    startJit();
  // else the running compile is for an older scene; pollJit starts ours
}

void Repl::startJit() {
  jitJobFor_ = compiled_;
  jit::JitOptions jo;
  jo.optLevel = opt_.jitOptLevel;
  jo.tiered = true; // -O0 code at once, -O3 when it is ready
  jitJob_ = std::async(std::launch::async, [c = compiled_, jo] {
    JitResult r;
    auto start = Clock::now();
    r.backend = jit::compileScene(c->scene, jo, &r.error); // (shares the scene)
    r.ms = msSince(start);
    return r;
  });
}

void Repl::pollJit(bool wait) {
  while (jitJob_.valid()) {
    if (!wait && jitJob_.wait_for(std::chrono::seconds(0)) != std::future_status::ready)
      return;
    JitResult r = jitJob_.get();
    std::shared_ptr<const Compilation> forScene = std::move(jitJobFor_);
    if (forScene == compiled_ && opt_.engine == "jit") {
      if (r.backend) {
        backend_ = std::move(r.backend);
        backendIsJit_ = true;
        timing_.jitMs = r.ms;
        reportTime("jit", r.ms);
      } else {
        jitFailedFor_ = compiled_;
        note("the JIT failed (" + r.error + "); using the interpreter");
      }
    }
    if (opt_.engine == "jit" && !backendIsJit_ && jitFailedFor_ != compiled_)
      startJit(); // the finished one was for an older scene
  }
}

bool Repl::loadFile(const std::string &path, size_t argCol) {
  std::string error;
  SourcePtr source = readSourceFile(path, &error);
  if (!source) {
    if (argCol > 0) {
      lineError(argCol, argCol + path.size(), error);
    } else {
      err_ << "csgc: error: " << error << "\n";
      failed_ = true;
    }
    return false;
  }
  // Checked alone first, so its mistakes point into the file itself.
  Compilation alone(source);
  compileSource(alone);
  err_ << alone.diags.render(opt_.color);
  if (alone.diags.hasErrors()) {
    failed_ = true;
    return false;
  }
  Entry e;
  e.line = std::max<uint32_t>(line_, 1);
  e.text = std::string(source->text());
  while (!e.text.empty() && (e.text.back() == '\n' || isBlank(e.text.back())))
    e.text.pop_back();
  e.file = path;
  if (e.text.empty()) {
    out_ << "loaded " << path << ": nothing in it\n";
    return true;
  }
  if (!submit(e, false))
    return false;
  // The file occupies the session lines from here on; typing resumes after it.
  line_ = e.lastLine();
  out_ << "loaded " << path << " as <repl>:" << e.line << "-" << e.lastLine() << " (" << scene()->leaves.size()
       << " leaves in the scene)\n";
  return true;
}

// --- queries ----------------------------------------------------------------------

bool Repl::handleQuery(const std::string &line) {
  Split s = splitFirstWord(line);
  if (!isQueryWord(s.word))
    return false;
  // `ray = 2;` or `all(...)` would be language; queries take numbers only.
  if (!s.rest.empty() && (s.rest.front() == '=' || s.rest.front() == '('))
    return false;
  if (opt_.precision == "f32")
    answerQuery<float>(s.word, s.rest, s.restCol);
  else
    answerQuery<double>(s.word, s.rest, s.restCol);
  return true;
}

template <class T> void Repl::answerQuery(const std::string &word, std::string_view args, size_t argsCol) {
  if (word == "ray" || word == "all" || word == "bounds")
    pollJit(true); // outside the query's own time: :time reports the JIT apart
  auto start = Clock::now();
  const size_t argsEnd = argsCol + std::max<size_t>(args.size(), 1);
  auto label = [this](int leaf) { return leafLabel(leaf); };
  std::string error;
  if (word == "bounds") {
    if (!args.empty())
      return lineError(argsCol, argsEnd, "bounds takes no arguments");
    out_ << boundsAnswer(*table());
  } else if (word == "ray" || word == "all") {
    T r[6];
    if (!driver::parseNumbers<T>(args, 6, r, &error))
      return lineError(argsCol, argsEnd, error + " (" + word + " px py pz dx dy dz)");
    if (!normalizeDirection(r + 3))
      return lineError(argsCol, argsEnd, "the direction is zero");
    out_ << rayAnswer<T>(*table(), r, r + 3, word == "all", label);
  } else {
    T p[3];
    if (!driver::parseNumbers<T>(args, 3, p, &error))
      return lineError(argsCol, argsEnd, error + " (" + word + " x y z)");
    if (word == "inside") {
      std::vector<int> leaves;
      bool in = engines_->interp<T>().inside(p, &leaves);
      out_ << insideAnswer(in, leaves, label);
    } else {
      const SdfEvaluator<T> &sdf = engines_->sdf<T>();
      T dist = sdf.distance(p);
      // A bound is |f| <= the true distance, with the right sign.
      out_ << "dist=" << formatNumber(dist)
           << (sdf.exact() ? " exact\n" : " bound (the true distance is at least this)\n");
    }
  }
  reportTime("query", msSince(start));
}

std::string Repl::leafLabel(int leaf) const {
  const ir::Scene *s = scene();
  if (!s || leaf < 0 || leaf >= static_cast<int>(s->leaves.size()))
    return "none";
  const ir::Leaf &l = s->leaves[leaf];
  return std::to_string(leaf) + " " + l.kindName + " " + program_.describe(l.range);
}

// --- commands ---------------------------------------------------------------------

void Repl::handleCommand(const std::string &line) {
  Split s = splitFirstWord(line);
  const std::string &cmd = s.word;
  const size_t argsEnd = s.restCol + std::max<size_t>(s.rest.size(), 1);
  auto noArgs = [&]() {
    if (s.rest.empty())
      return true;
    lineError(s.restCol, argsEnd, cmd + " takes no arguments");
    return false;
  };
  if (cmd == ":quit" || cmd == ":q" || cmd == ":exit") {
    quit_ = true;
  } else if (cmd == ":help" || cmd == ":h" || cmd == ":?") {
    help();
  } else if (cmd == ":time") {
    if (noArgs()) {
      timing_on_ = !timing_on_;
      out_ << "timing " << (timing_on_ ? "on" : "off") << "\n";
    }
  } else if (cmd == ":engine") {
    if (s.rest.empty()) {
      table();
      out_ << "engine=" << opt_.engine << " (" << backendName() << ")\n";
    } else if (s.rest == "jit" || s.rest == "interp") {
      opt_.engine = std::string(s.rest);
      pollJit(true); // nothing half-built survives a change of engine
      engines_.reset();
      backend_.reset();
      makeBackend();
      out_ << "engine=" << opt_.engine << "\n";
    } else {
      lineError(s.restCol, argsEnd, "unknown engine '" + std::string(s.rest) + "' (jit or interp)");
    }
  } else if (cmd == ":precision") {
    if (s.rest.empty()) {
      out_ << "precision=" << opt_.precision << "\n";
    } else if (s.rest == "f32" || s.rest == "f64") {
      opt_.precision = std::string(s.rest);
      out_ << "precision=" << opt_.precision << "\n";
    } else {
      lineError(s.restCol, argsEnd, "unknown precision '" + std::string(s.rest) + "' (f32 or f64)");
    }
  } else if (cmd == ":ast") {
    if (noArgs())
      out_ << dumpAst(compiled_->ast);
  } else if (cmd == ":ir") {
    if (noArgs())
      out_ << ir::dump(*scene());
  } else if (cmd == ":llvm") {
    if (noArgs()) {
      std::string error;
      std::string ir = jit::emitLlvmIr(*scene(), jit::JitOptions{}, &error);
      if (ir.empty())
        lineError(1, cmd.size() + 1, "cannot emit LLVM IR: " + error);
      else
        out_ << ir;
    }
  } else if (cmd == ":list") {
    if (noArgs())
      listCommand();
  } else if (cmd == ":undo") {
    if (!noArgs())
      return;
    if (program_.empty())
      return lineError(1, cmd.size() + 1, "nothing to undo");
    Entry last = program_.entries().back();
    program_.removeLast();
    recompile();
    std::string first = last.file.empty() ? last.text.substr(0, last.text.find('\n')) : ":load " + last.file;
    out_ << "removed " << first << "\n";
  } else if (cmd == ":reset") {
    if (!noArgs())
      return;
    program_.clear();
    recompile();
    out_ << "scene cleared\n";
  } else if (cmd == ":load") {
    if (s.rest.empty())
      return lineError(1, cmd.size() + 1, "usage: :load FILE");
    loadFile(std::string(s.rest), s.restCol);
  } else if (cmd == ":save") {
    if (s.rest.empty())
      return lineError(1, cmd.size() + 1, "usage: :save FILE");
    saveCommand(std::string(s.rest), s.restCol);
  } else if (cmd == ":render") {
    renderCommand(s.rest, s.restCol);
  } else {
    size_t col = line.find(':') + 1;
    lineError(col, col + cmd.size(), "unknown command '" + cmd + "' (:help lists them)");
  }
}

void Repl::listCommand() {
  const auto &entries = program_.entries();
  if (entries.empty()) {
    out_ << "no statements\n";
    return;
  }
  for (size_t i = 0; i < entries.size(); ++i) {
    const Entry &e = entries[i];
    std::string head = std::to_string(i + 1) + "  <repl>:" + std::to_string(e.line) + "  ";
    if (!e.file.empty()) {
      out_ << head << "// " << e.file << ", " << e.lineCount() << " lines (<repl>:" << e.line << "-"
           << e.lastLine() << ")\n";
      continue;
    }
    std::string indent(head.size(), ' ');
    size_t begin = 0;
    bool firstLine = true;
    while (begin <= e.text.size()) {
      size_t end = e.text.find('\n', begin);
      if (end == std::string::npos)
        end = e.text.size();
      out_ << (firstLine ? head : indent) << e.text.substr(begin, end - begin) << "\n";
      firstLine = false;
      begin = end + 1;
    }
  }
}

void Repl::saveCommand(const std::string &path, size_t argsCol) {
  const size_t argsEnd = argsCol + path.size();
  // Written beside the target and renamed over it, so a failure never leaves
  // a half-written file under the real name.
  std::string temp = path + ".XXXXXX";
  std::vector<char> name(temp.begin(), temp.end());
  name.push_back('\0');
  int fd = mkstemp(name.data());
  if (fd < 0)
    return lineError(argsCol, argsEnd, "cannot write '" + path + "': " + systemError(errno));
  std::string text = program_.fileText();
  size_t done = 0;
  bool ok = true;
  while (done < text.size()) {
    ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0) {
      if (errno == EINTR)
        continue;
      ok = false;
      break;
    }
    done += static_cast<size_t>(n);
  }
  std::string why = ok ? "" : systemError(errno);
  if (::close(fd) != 0 && ok) {
    ok = false;
    why = systemError(errno);
  }
  // mkstemp makes the file 0600; a saved model is an ordinary file.
  ::chmod(name.data(), 0644);
  if (ok && std::rename(name.data(), path.c_str()) != 0) {
    ok = false;
    why = systemError(errno);
  }
  if (!ok) {
    std::remove(name.data());
    return lineError(argsCol, argsEnd, "cannot write '" + path + "': " + why);
  }
  out_ << "saved " << program_.entries().size() << " statements to " << path << "\n";
}

void Repl::renderCommand(std::string_view args, size_t argsCol) {
  const size_t argsEnd = argsCol + std::max<size_t>(args.size(), 1);
  CLI::App app{"Render the scene to an image, with the options of `csgc render`", ":render"};
  render::RenderOptions opt;
  std::string positional;
  app.add_option("OUT", positional, "image to write (or -o OUT)");
  render::addRenderOptions(app, opt);
  try {
    app.parse(std::string(args), false);
  } catch (const CLI::CallForHelp &) {
    out_ << app.help();
    return;
  } catch (const CLI::ParseError &e) {
    std::string message = e.what();
    if (!message.empty())
      message[0] = static_cast<char>(std::tolower(static_cast<unsigned char>(message[0])));
    return lineError(argsCol, argsEnd, ":render: " + message);
  }
  if (!positional.empty())
    opt.output = positional;
  if (opt.output.empty())
    return lineError(argsCol, argsEnd, "usage: :render OUT [options] (:render --help lists them)");
  opt.progress = false;
  std::string error;
  render::RenderStats stats;
  auto start = Clock::now();
  render::SceneView view = driver::sceneView(*scene(), *table());
  if (!render::renderToFiles(view, opt, &stats, &error))
    return lineError(argsCol, argsEnd, error);
  if (!opt.quiet)
    out_ << "wrote " << opt.output << " (" << stats.width << "x" << stats.height << ")\n";
  if (opt.stats)
    out_ << render::formatStats(stats);
  reportTime("render", msSince(start));
}

void Repl::help() {
  out_ << "Type statements of the .csg language (they may span lines); each is checked with the\n"
          "ones before it and the scene is recompiled. Queries and commands:\n"
          "  ray px py pz dx dy dz   the first crossing: t, point, normal, entering/leaving, leaf\n"
          "  all px py pz dx dy dz   every crossing along the ray, in order\n"
          "  inside x y z            whether the point is in the solid, and in which leaves\n"
          "  dist x y z              signed distance to the surface: 'exact', or a 'bound'\n"
          "                          (the true distance is at least that much)\n"
          "  bounds                  the scene's conservative box\n"
          "  :engine [jit|interp]    the backend for ray queries (now " << opt_.engine << ")\n"
          "  :precision [f32|f64]    the precision of queries (now " << opt_.precision << ")\n"
          "  :time                   toggle timing of each compile and query\n"
          "  :ast  :ir  :llvm        the program's syntax tree, scene IR, LLVM IR\n"
          "  :list  :undo  :reset    the accepted statements; drop the last; drop all\n"
          "  :load FILE  :save FILE  add a file's statements; write the statements as a .csg file\n"
          "  :render OUT [options]   an image, with the options of `csgc render` (:render --help)\n"
          "  :help  :quit            this text; leave (or Ctrl-D)\n";
}

// --- reporting --------------------------------------------------------------------

void Repl::lineError(size_t beginCol, size_t endCol, const std::string &message) {
  // The line is placed at its session line so the rendering reads
  // "<repl>:LINE:COL:" with the line and a caret, like compiler errors.
  std::string text(line_ > 0 ? line_ - 1 : 0, '\n');
  uint32_t offset = static_cast<uint32_t>(text.size());
  text += lineText_;
  auto source = std::make_shared<SourceBuffer>("<repl>", text);
  DiagnosticSink sink(source);
  size_t lineEnd = lineText_.size() + 1;
  beginCol = std::clamp<size_t>(beginCol, 1, lineEnd);
  endCol = std::clamp<size_t>(endCol, beginCol + 1, lineEnd + 1);
  sink.error(source->rangeAt(offset + uint32_t(beginCol - 1), offset + uint32_t(endCol - 1)), message);
  err_ << sink.render(opt_.color);
  err_.flush();
  failed_ = true;
}

void Repl::note(const std::string &message) { err_ << "<repl>: note: " << message << "\n"; }

void Repl::reportTime(const char *what, double ms) {
  if (!timing_on_)
    return;
  char buf[128];
  if (std::string_view(what) == "compile")
    std::snprintf(buf, sizeof buf, "time: compile %.3f ms (front end %.3f ms, interpreter %.3f ms)%s\n", ms,
                  timing_.frontEndMs, timing_.interpMs, opt_.engine == "jit" ? "; the JIT compiles behind" : "");
  else if (std::string_view(what) == "jit")
    std::snprintf(buf, sizeof buf, "time: jit %.3f ms (on its worker thread)\n", ms);
  else
    std::snprintf(buf, sizeof buf, "time: %s %.3f ms\n", what, ms);
  err_ << buf;
}

// --- completion -------------------------------------------------------------------

std::vector<std::string> Repl::completions(std::string_view before, std::string_view word) const {
  std::vector<std::string> pool;
  std::string_view context = trim(before);
  if (!continuing() && context.empty()) {
    pool.assign(std::begin(kCommands), std::end(kCommands));
    if (word.empty() || word.front() != ':') {
      pool.insert(pool.end(), std::begin(kQueries), std::end(kQueries));
      pool.insert(pool.end(), std::begin(kNodes), std::end(kNodes));
    }
  } else if (!continuing() && context == ":engine") {
    pool = {"jit", "interp"};
  } else if (!continuing() && context == ":precision") {
    pool = {"f32", "f64"};
  } else {
    pool.assign(std::begin(kNodes), std::end(kNodes));
    pool.insert(pool.end(), std::begin(kFunctions), std::end(kFunctions));
  }
  // Names the session has assigned complete everywhere a statement can go.
  if (compiled_ && (context.empty() || context.front() != ':'))
    for (const ast::StmtPtr &st : compiled_->ast.statements)
      if (st && st->kind == ast::StmtKind::Assignment)
        pool.push_back(st->name);
  std::vector<std::string> out;
  for (std::string &w : pool)
    if (w.size() >= word.size() && std::string_view(w).substr(0, word.size()) == word)
      out.push_back(std::move(w));
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

} // namespace csgc::repl
