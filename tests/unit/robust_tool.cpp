// robust_tool.cpp: the csgc executable on hostile input, end to end: files
// past each limit give one clear error and exit 1; `query` answers every
// line in order, and flushes each answer before it reports a bad line, so
// stdout and stderr read together stay in step with the input.
#include "tests/unit/robust_support.h"
#include "compiler/parse/parser.h"

#include <catch2/catch.hpp>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <csignal>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

namespace fs = std::filesystem;

namespace {

fs::path scratch() {
  static const fs::path dir = [] {
    fs::path d = fs::temp_directory_path() / ("csgc_robust_" + std::to_string(getpid()));
    fs::create_directories(d);
    return d;
  }();
  return dir;
}

fs::path writeFile(const std::string &name, const std::string &text) {
  fs::path p = scratch() / name;
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

std::string readFile(const fs::path &p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct ToolRun {
  int status = -1;
  std::string out; // stdout, with stderr merged in when asked
  std::string err;
};

// Runs `csgc ARGS < stdin`; with `merge`, stderr goes to the same pipe as
// stdout, so the order of writes to the two is visible.
ToolRun runTool(const std::string &args, const std::string &stdinText = "", bool merge = false) {
  static int n = 0;
  const std::string tag = std::to_string(n++);
  fs::path in = writeFile("in" + tag, stdinText), out = scratch() / ("out" + tag), err = scratch() / ("err" + tag);
  std::string cmd = std::string("'") + CSGC_BINARY + "' " + args + " < '" + in.string() + "' > '" + out.string() +
                    "' " + (merge ? "2>&1" : "2> '" + err.string() + "'");
  ToolRun r;
  int w = std::system(cmd.c_str());
  r.status = WIFEXITED(w) ? WEXITSTATUS(w) : -1;
  r.out = readFile(out);
  r.err = merge ? "" : readFile(err);
  return r;
}

std::vector<std::string> lines(const std::string &text) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  for (std::string line; std::getline(ss, line);)
    out.push_back(line);
  return out;
}

size_t count(const std::string &text, const std::string &what) {
  size_t n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1))
    ++n;
  return n;
}

using csgc::test::repeat;

} // namespace

TEST_CASE("robust: query answers every line in order and flushes before each error", "[robust][tool]") {
  fs::path scene = writeFile("cube2.csg", "cube(2);\n");
  const std::string longToken(100000, 'x');
  const std::string input = "-1 1 1 1 0 0\n"
                            "garbage\n"
                            "1 1 1 0 0 1\n"
                            "\n"
                            "# a comment\n"
                            "1 2 3 4 5\n"
                            "10 0 10 0 0 -1\n"
                            "1e5000 0 0 1 0 0\n"
                            "0 0 0 0 0 0\n" +
                            longToken + " 0 0 1 0 0\n" +
                            "1 2 3 \x01\x02 5 6\n"
                            "-1 1 1 1 0 0\n";
  const std::vector<std::string> want = {
      "1",
      "nan",
      "csgc: error: <stdin>:2: expected 6 numbers, got 1",
      "1",
      "nan",
      "csgc: error: <stdin>:6: expected 6 numbers, got 5",
      "inf",
      "nan",
      "csgc: error: <stdin>:8: '1e5000' is out of range",
      "nan",
      "csgc: error: <stdin>:9: the direction is zero",
      "nan",
      "csgc: error: <stdin>:10: '" + std::string(40, 'x') + "' is not a decimal number",
      "nan",
      "csgc: error: <stdin>:11: '??' is not a decimal number",
      "1",
  };
  for (const char *options : {"--engine interp", "", "--precision ref", "--precision f32 --engine interp"}) {
    INFO("csgc query " << options);
    ToolRun r = runTool("query '" + scene.string() + "' " + options, input, /*merge=*/true);
    CHECK(r.status == 1);
    CHECK(lines(r.out) == want);
  }
  // A last line without its newline is answered too, a NUL in a line is
  // not a number, and a CR before the newline is a blank.
  const char raw[] = "1 2\0 3 4 5 6\n-1 1 1 1 0 0\r\n-1 1 1 1 0 0";
  ToolRun r = runTool("query '" + scene.string() + "'", std::string(raw, sizeof raw - 1), /*merge=*/true);
  CHECK(r.status == 1);
  CHECK(lines(r.out) == std::vector<std::string>{"nan", "csgc: error: <stdin>:1: '2?' is not a decimal number", "1", "1"});
}

TEST_CASE("robust: csgc check on files past each limit", "[robust][tool]") {
  SECTION("a million nested groups") {
    fs::path p = writeFile("nested.csg", repeat("group(){", 1000000) + repeat("}", 1000000) + "\n");
    ToolRun r = runTool("check '" + p.string() + "'");
    CHECK(r.status == 1);
    CHECK(r.err.find("nested.csg:1:2056: error: nesting too deep (limit 256)") != std::string::npos);
    CHECK(count(r.err, "error:") == 1);
  }
  SECTION("more statements and expressions than kMaxSyntaxNodes") {
    REQUIRE(csgc::kMaxSyntaxNodes == 2000000);
    // two nodes a line (the statement and its number)
    fs::path p = writeFile("cubes.csg", repeat("cube(1);\n", 1000001));
    ToolRun r = runTool("check '" + p.string() + "'");
    CHECK(r.status == 1);
    CHECK(r.err.find("cubes.csg:1000001:1: error: file has too many statements and expressions (limit 2000000)") !=
          std::string::npos);
    CHECK(count(r.err, "error:") == 1);
  }
  SECTION("more leaves than kMaxLeaves") {
    fs::path p = writeFile("leaves.csg", repeat("sphere();\n", 100001));
    ToolRun r = runTool("check '" + p.string() + "'");
    CHECK(r.status == 1);
    CHECK(r.err.find("leaves.csg:100001:1: error: scene has too many leaves (limit 100000)") != std::string::npos);
    CHECK(count(r.err, "error:") == 1);
  }
  SECTION("a file over 64 MiB") {
    fs::path p = writeFile("huge.csg", "");
    fs::resize_file(p, csgc::kMaxSourceBytes + 1); // sparse: costs no disk
    ToolRun r = runTool("check '" + p.string() + "'");
    CHECK(r.status == 1);
    CHECK(r.err == "csgc: error: '" + p.string() + "' is too large (limit 64 MiB)\n");
  }
  SECTION("a megabyte of binary junk") {
    std::string junk(1 << 20, '\0');
    uint64_t x = 88172645463325252ull;
    for (char &ch : junk) {
      x ^= x << 13, x ^= x >> 7, x ^= x << 17;
      ch = static_cast<char>(x >> 56);
    }
    fs::path p = writeFile("junk.csg", junk);
    ToolRun r = runTool("check '" + p.string() + "'");
    CHECK(r.status == 1);
    CHECK(count(r.err, ": error: ") == 100);
    CHECK(r.err.find("junk.csg: note: too many errors; only the first 100 are shown") != std::string::npos);
    CHECK(r.err.size() < 100000);
  }
  SECTION("a directory and a missing file") {
    ToolRun dir = runTool("check '" + scratch().string() + "'");
    CHECK(dir.status == 1);
    CHECK(dir.err.find("it is a directory") != std::string::npos);
    ToolRun missing = runTool("check '" + (scratch() / "no-such.csg").string() + "'");
    CHECK(missing.status == 1);
    CHECK(missing.err.find("no such file") != std::string::npos);
  }
}

namespace {

// Starts `csgc ARGS` (stdout and stderr to /dev/null), waits until a
// temporary file appears in `dir` (a name holding `marker`), interrupts the
// process with SIGINT there and returns its wait status; -1 when the process
// ended before any temporary was seen.
int interruptWhileWriting(const std::string &args, const fs::path &dir, const std::string &marker) {
  std::string cmd = std::string("exec '") + CSGC_BINARY + "' " + args + " >/dev/null 2>&1";
  pid_t pid = fork();
  if (pid == 0) {
    execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char *>(nullptr));
    _exit(127);
  }
  for (;;) {
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid)
      return -1; // finished first
    for (const auto &e : fs::directory_iterator(dir)) {
      if (e.path().filename().string().find(marker) != std::string::npos) {
        kill(pid, SIGINT);
        waitpid(pid, &status, 0);
        return status;
      }
    }
    usleep(500);
  }
}

std::vector<std::string> filesIn(const fs::path &dir) {
  std::vector<std::string> names;
  for (const auto &e : fs::directory_iterator(dir))
    names.push_back(e.path().filename().string());
  return names;
}

} // namespace

TEST_CASE("robust: an interrupt while writing leaves neither a partial output nor a temporary", "[robust][tool]") {
  SECTION("render (colour and depth images)") {
    fs::path dir = scratch() / "interrupt-render";
    fs::create_directories(dir);
    std::string scene = std::string(CSGC_SOURCE_DIR) + "/examples/showcase.csg";
    // Big images take long enough to encode for the interrupt to land
    // while a temporary exists.
    int status = interruptWhileWriting("render '" + scene + "' --size 4000x3000 --quiet -o '" +
                                           (dir / "out.png").string() + "' --depth '" + (dir / "d.exr").string() + "'",
                                       dir, ".csgc-tmp-");
    REQUIRE(status != -1);
    CHECK(WIFSIGNALED(status));
    CHECK(WTERMSIG(status) == SIGINT);
    CHECK(filesIn(dir) == std::vector<std::string>{});
  }
  SECTION("compile (object file and header)") {
    fs::path dir = scratch() / "interrupt-compile";
    fs::create_directories(dir);
    // A few hundred leaves: seconds of code generation.
    std::string text = "union() {\n";
    for (int i = 0; i < 300; ++i)
      text += "  translate([" + std::to_string(i % 17) + ", " + std::to_string(i / 17) + ", 0]) cube(0.5);\n";
    fs::path scene = writeFile("many.csg", text + "}\n");
    int status = interruptWhileWriting("compile '" + scene.string() + "' -o '" + (dir / "s.o").string() +
                                           "' --header '" + (dir / "s.h").string() + "'",
                                       dir, ".tmp");
    REQUIRE(status != -1);
    CHECK(WIFSIGNALED(status));
    CHECK(WTERMSIG(status) == SIGINT);
    CHECK(filesIn(dir) == std::vector<std::string>{});
  }
}

TEST_CASE("robust: compile and dump take -O 0..3 and refuse other levels", "[robust][tool]") {
  fs::path scene = writeFile("opt_cube.csg", "difference() { cube(2, center = true); sphere(1.2); }\n");
  fs::path dir = scratch() / "opt-levels";
  fs::create_directories(dir);
  std::string objects[2], irs[2];
  for (int k = 0; k < 2; ++k) {
    const std::string level = k == 0 ? "0" : "3";
    const fs::path object = dir / ("s" + level + ".o");
    ToolRun r = runTool("compile '" + scene.string() + "' -O " + level + " -o '" + object.string() + "'");
    INFO(r.err);
    CHECK(r.status == 0);
    CHECK(fs::file_size(object) > 0);
    objects[k] = readFile(object);
    ToolRun ir = runTool("dump --llvm -O " + level + " '" + scene.string() + "'");
    CHECK(ir.status == 0);
    CHECK(ir.out.find("define") != std::string::npos);
    irs[k] = ir.out;
  }
  // The level reaches LLVM: -O0 code is not -O3 code (the object test
  // checks that their answers are the same).
  CHECK(objects[0] != objects[1]);
  CHECK(irs[0] != irs[1]);
  for (const char *bad : {"4", "-1", "fast"}) {
    INFO("-O " << bad);
    ToolRun r = runTool("compile '" + scene.string() + "' -O " + bad + " -o '" + (dir / "bad.o").string() + "'");
    CHECK(r.status != 0);
    CHECK(r.err.find("opt-level") != std::string::npos);
    CHECK(!fs::exists(dir / "bad.o"));
  }
}
