// exports.cpp: OpenSCAD runs, the export cache, scanning export text.
#include "tests/openscad/exports.h"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

extern char **environ;

namespace csgc::openscad {

namespace fs = std::filesystem;

bool readFile(const std::string &path, std::string &out) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::ostringstream ss;
  ss << in.rdbuf();
  out = ss.str();
  return true;
}

namespace {

bool writeFile(const std::string &path, const std::string &text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  return bool(out);
}

// True when `target` exists and is at least as new as every source.
bool upToDate(const std::string &target, std::initializer_list<std::string> sources) {
  std::error_code ec;
  const auto t = fs::last_write_time(target, ec);
  if (ec) return false;
  for (const std::string &s : sources) {
    const auto ts = fs::last_write_time(s, ec);
    if (ec || ts > t) return false;
  }
  return true;
}

} // namespace

std::string findOpenscad() {
  if (const char *env = std::getenv("CSGC_OPENSCAD"); env && *env)
    return access(env, X_OK) == 0 ? std::string(env) : std::string();
  const char *path = std::getenv("PATH");
  std::istringstream dirs(path ? path : "/usr/bin:/bin");
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    const std::string candidate = (dir.empty() ? "." : dir) + "/openscad";
    if (access(candidate.c_str(), X_OK) == 0) return candidate;
  }
  return {};
}

std::vector<std::string> listExamples(const std::string &examplesDir) {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto &category : fs::directory_iterator(examplesDir, ec)) {
    if (!category.is_directory()) continue;
    for (const auto &f : fs::directory_iterator(category.path(), ec))
      if (f.path().extension() == ".scad") out.push_back(fs::absolute(f.path()).string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

bool isModeledNode(const std::string &name) {
  static const char *const kModeled[] = {
      "cube",  "sphere",    "cylinder", "polyhedron", "plane",     "cone",
      "infinite_cylinder", "union", "intersection", "difference", "group", "render",
      "color", "multmatrix", "translate", "rotate", "scale", "mirror"};
  for (const char *m : kModeled)
    if (name == m) return true;
  return false;
}

UnsupportedNode firstUnsupportedNode(const std::string &text) {
  unsigned line = 1, col = 1;
  int depth = 0; // ( and [ nesting: inside it we are in arguments, not nodes
  size_t i = 0;
  auto advance = [&](size_t n) {
    for (size_t k = 0; k < n && i < text.size(); ++k, ++i) {
      if (text[i] == '\n') {
        ++line;
        col = 1;
      } else {
        ++col;
      }
    }
  };
  while (i < text.size()) {
    const char c = text[i];
    if (c == '"') { // a string, with backslash escapes
      advance(1);
      while (i < text.size() && text[i] != '"') advance(text[i] == '\\' ? 2 : 1);
      advance(1);
    } else if (c == '/' && i + 1 < text.size() && text[i + 1] == '/') {
      while (i < text.size() && text[i] != '\n') advance(1);
    } else if (c == '/' && i + 1 < text.size() && text[i + 1] == '*') {
      advance(2);
      while (i < text.size() && text.compare(i, 2, "*/") != 0) advance(1);
      advance(2);
    } else if (c == '(' || c == '[') {
      ++depth;
      advance(1);
    } else if (c == ')' || c == ']') {
      --depth;
      advance(1);
    } else if (std::isalpha(static_cast<unsigned char>(c)) || c == '_' || c == '$') {
      const unsigned l = line, k = col;
      size_t j = i;
      while (j < text.size() && (std::isalnum(static_cast<unsigned char>(text[j])) ||
                                 text[j] == '_' || text[j] == '$'))
        ++j;
      const std::string name = text.substr(i, j - i);
      advance(j - i);
      size_t p = i;
      while (p < text.size() && std::isspace(static_cast<unsigned char>(text[p]))) ++p;
      const bool isNode = depth == 0 && p < text.size() && text[p] == '(';
      if (isNode && !isModeledNode(name)) return UnsupportedNode{name, l, k};
    } else {
      advance(1);
    }
  }
  return {};
}

std::string withFragments(const std::string &csgText, int fn) {
  std::string out;
  out.reserve(csgText.size());
  size_t i = 0;
  while (i < csgText.size()) {
    const size_t at = csgText.find("$fn", i);
    if (at == std::string::npos) {
      out.append(csgText, i, std::string::npos);
      break;
    }
    size_t p = at + 3;
    while (p < csgText.size() && csgText[p] == ' ') ++p;
    if (p >= csgText.size() || csgText[p] != '=') { // not an assignment: copy and go on
      out.append(csgText, i, at + 3 - i);
      i = at + 3;
      continue;
    }
    ++p;
    while (p < csgText.size() && csgText[p] == ' ') ++p;
    size_t q = p;
    while (q < csgText.size() && (std::isdigit(static_cast<unsigned char>(csgText[q])) ||
                                  csgText[q] == '.' || csgText[q] == 'e' || csgText[q] == '-' ||
                                  csgText[q] == '+'))
      ++q;
    out.append(csgText, i, p - i);
    out += std::to_string(fn);
    i = q;
  }
  return out;
}

int runProgram(const std::vector<std::string> &argv, const std::string &logPath,
               double *seconds) {
  std::vector<char *> args;
  for (const std::string &a : argv) args.push_back(const_cast<char *>(a.c_str()));
  args.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, logPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                   0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  const auto start = std::chrono::steady_clock::now();
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) return -1;
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return -1;
  if (seconds)
    *seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

bool exportExample(const ExportOptions &opt, const std::string &scad, Example &out,
                   std::string *error) {
  const fs::path source(scad);
  out = Example{};
  out.name = source.stem().string();
  out.scad = scad;
  // Category folder in the name keeps the cache unambiguous.
  const std::string stem =
      (fs::path(opt.cacheDir) / (source.parent_path().filename().string() + "-" + out.name))
          .string();
  out.csg = stem + ".csg";
  // The .csg export: OpenSCAD resolves relative paths oddly, so only absolute ones.
  if (!upToDate(out.csg, {scad})) {
    double secs = 0;
    const int rc = runProgram({opt.openscad, "-o", out.csg, scad}, stem + ".csg.log", &secs);
    if (rc != 0 || !fs::exists(out.csg)) {
      if (error) *error = "openscad failed to export " + scad + " (see " + stem + ".csg.log)";
      return false;
    }
    out.csgExportSeconds = secs;
  }
  std::string text;
  if (!readFile(out.csg, text)) {
    if (error) *error = "cannot read " + out.csg;
    return false;
  }
  out.firstUnsupported = firstUnsupportedNode(text);
  out.pure3d = out.firstUnsupported.name.empty();
  if (!out.pure3d) return true;

  const std::string meshStem = stem + ".fn" + std::to_string(opt.fn);
  out.meshCsg = meshStem + ".csg";
  out.stl = meshStem + ".stl";
  const std::string timeFile = meshStem + ".seconds";
  if (!upToDate(out.meshCsg, {out.csg}) && !writeFile(out.meshCsg, withFragments(text, opt.fn))) {
    if (error) *error = "cannot write " + out.meshCsg;
    return false;
  }
  // A cached render is valid when its time stamp file is newer than the
  // mesh source; an empty model leaves a time stamp and no STL.
  if (!upToDate(timeFile, {out.meshCsg})) {
    std::error_code ec;
    fs::remove(out.stl, ec);
    double secs = 0;
    const int rc = runProgram({opt.openscad, "--export-format", "binstl", "-o", out.stl, out.meshCsg},
                              meshStem + ".stl.log", &secs);
    std::string log;
    readFile(meshStem + ".stl.log", log);
    const bool empty = log.find("top level object is empty") != std::string::npos;
    if ((rc != 0 || !fs::exists(out.stl)) && !empty) {
      if (error) *error = "openscad failed to render " + out.meshCsg + " (see " + meshStem + ".stl.log)";
      return false;
    }
    if (!writeFile(timeFile, std::to_string(secs) + "\n")) {
      if (error) *error = "cannot write " + timeFile;
      return false;
    }
  }
  std::string secs;
  if (readFile(timeFile, secs)) out.stlRenderSeconds = std::atof(secs.c_str());
  out.emptyModel = !fs::exists(out.stl);
  return true;
}

} // namespace csgc::openscad
