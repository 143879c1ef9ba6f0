// cmd_query.cpp: `csgc query FILE`: rays on stdin, distances on stdout.
#include "driver/commands.h"
#include "driver/common.h"
#include "driver/query_line.h"

#include "compiler/interp/interpreter.h"

#include <cmath>
#include <cstdio>
#include <vector>

namespace csgc::driver {
namespace {

struct QueryArgs {
  std::string path;
  std::string engine = "jit";
  std::string precision = "f64";
  bool normal = false;
  bool all = false;
  double tmin = 0;
  CheckOptions check;
};

// One answer: t, normal, entering, per crossing.
template <class T> struct Answer {
  T t;
  T n[3];
};

// Adapts a backend table or the reference interpreter to one interface.
template <class T> struct Engine;

template <> struct Engine<double> {
  const csgc_scene &s;
  bool hit(const double o[3], const double d[3], double tmin, Answer<double> &a) const {
    csgc_hit_f64 h;
    s.hit_f64(s.self, o, d, tmin, &h);
    a.t = h.t;
    for (int i = 0; i < 3; ++i)
      a.n[i] = h.normal[i];
    return std::isfinite(h.t);
  }
  double phi(const double o[3], const double d[3], double tmin) const { return s.phi_f64(s.self, o, d, tmin); }
  void all(const double o[3], const double d[3], double tmin, std::vector<Answer<double>> &out) const {
    std::vector<csgc_crossing_f64> buf(std::max(1, s.max_crossings));
    int n = s.crossings_f64(s.self, o, d, tmin, buf.data(), static_cast<int32_t>(buf.size()));
    out.clear();
    for (int i = 0; i < n && i < static_cast<int>(buf.size()); ++i)
      out.push_back({buf[i].t, {buf[i].normal[0], buf[i].normal[1], buf[i].normal[2]}});
  }
};

template <> struct Engine<float> {
  const csgc_scene &s;
  bool hit(const float o[3], const float d[3], float tmin, Answer<float> &a) const {
    csgc_hit_f32 h;
    s.hit_f32(s.self, o, d, tmin, &h);
    a.t = h.t;
    for (int i = 0; i < 3; ++i)
      a.n[i] = h.normal[i];
    return std::isfinite(h.t);
  }
  float phi(const float o[3], const float d[3], float tmin) const { return s.phi_f32(s.self, o, d, tmin); }
  void all(const float o[3], const float d[3], float tmin, std::vector<Answer<float>> &out) const {
    std::vector<csgc_crossing_f32> buf(std::max(1, s.max_crossings));
    int n = s.crossings_f32(s.self, o, d, tmin, buf.data(), static_cast<int32_t>(buf.size()));
    out.clear();
    for (int i = 0; i < n && i < static_cast<int>(buf.size()); ++i)
      out.push_back({buf[i].t, {buf[i].normal[0], buf[i].normal[1], buf[i].normal[2]}});
  }
};

template <> struct Engine<long double> {
  const Interpreter<long double> &interp;
  using T = long double;
  bool hit(const T o[3], const T d[3], T tmin, Answer<T> &a) const {
    RayHit<T> h = interp.hit(o, d, tmin);
    a.t = h.t;
    for (int i = 0; i < 3; ++i)
      a.n[i] = h.normal[i];
    return std::isfinite(h.t);
  }
  T phi(const T o[3], const T d[3], T tmin) const { return interp.phi(o, d, tmin); }
  void all(const T o[3], const T d[3], T tmin, std::vector<Answer<T>> &out) const {
    std::vector<RayHit<T>> hits;
    interp.crossings(o, d, tmin, hits);
    out.clear();
    for (const auto &h : hits)
      out.push_back({h.t, {h.normal[0], h.normal[1], h.normal[2]}});
  }
};

// Scales by the largest component first so that no square overflows.
template <class T> bool normalize(T d[3]) {
  T m = std::max({std::fabs(d[0]), std::fabs(d[1]), std::fabs(d[2])});
  if (!(m > 0) || !std::isfinite(m))
    return false;
  for (int i = 0; i < 3; ++i)
    d[i] /= m;
  T len = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  for (int i = 0; i < 3; ++i)
    d[i] /= len;
  return true;
}

template <class T> int runQueries(const Engine<T> &engine, const QueryArgs &args) {
  int status = 0;
  std::string text;
  long lineNo = 0;
  const T tmin = static_cast<T>(args.tmin);
  std::vector<Answer<T>> crossings;
  LineReader lines(stdin);
  while (lines.next(text)) {
    ++lineNo;
    if (isBlankQueryLine(text))
      continue;
    T ray[6];
    std::string error;
    bool ok = parseNumbers<T>(text, 6, ray, &error);
    if (ok && !normalize(ray + 3)) {
      ok = false;
      error = "the direction is zero";
    }
    if (!ok) {
      // answer the line first, so the output stays in step with the input
      std::fputs("nan\n", stdout);
      std::fflush(stdout);
      std::fprintf(stderr, "csgc: error: <stdin>:%ld: %s\n", lineNo, error.c_str());
      status = 1;
      continue;
    }
    std::string out;
    if (args.all) {
      engine.all(ray, ray + 3, tmin, crossings);
      if (crossings.empty())
        out = "inf";
      for (size_t i = 0; i < crossings.size(); ++i) {
        if (i)
          out += ' ';
        appendNumber(out, crossings[i].t);
        if (args.normal)
          for (int k = 0; k < 3; ++k) {
            out += ' ';
            appendNumber(out, crossings[i].n[k]);
          }
      }
    } else if (args.normal) {
      Answer<T> a;
      if (engine.hit(ray, ray + 3, tmin, a)) {
        appendNumber(out, a.t);
        for (int k = 0; k < 3; ++k) {
          out += ' ';
          appendNumber(out, a.n[k]);
        }
      } else {
        out = "inf";
      }
    } else {
      appendNumber(out, engine.phi(ray, ray + 3, tmin));
    }
    out += '\n';
    std::fputs(out.c_str(), stdout);
  }
  std::fflush(stdout);
  return status;
}

} // namespace

Command addQuery(CLI::App &app) {
  auto *cmd = app.add_subcommand(
      "query", "Answer rays read from stdin, one `px py pz dx dy dz` per line, with the distance to the "
               "first surface crossing (inf on a miss)");
  auto a = std::make_shared<QueryArgs>();
  cmd->add_option("FILE", a->path, "the .csg file")->required();
  cmd->add_option("--engine", a->engine, "jit (default) or interp")->check(CLI::IsMember({"jit", "interp"}));
  cmd->add_option("--precision", a->precision, "f32, f64 (default) or ref (extended precision, interpreter)")
      ->check(CLI::IsMember({"f32", "f64", "ref"}));
  cmd->add_flag("--normal", a->normal, "append the outward unit normal nx ny nz");
  cmd->add_flag("--all", a->all, "print every crossing with t >= tmin, ascending");
  cmd->add_option("--tmin", a->tmin, "the smallest t that counts (default 0)");
  addFacetsOption(*cmd, a->check);
  return [a] {
    auto c = compileFile(a->path, StopAfter::Lower, a->check);
    if (!c || !c->scene)
      return 1;
    if (!std::isfinite(a->tmin)) {
      std::fprintf(stderr, "csgc: error: --tmin must be finite\n");
      return 2;
    }
    if (a->precision == "ref") {
      Interpreter<long double> interp(*c->scene);
      return runQueries(Engine<long double>{interp}, *a);
    }
    EngineKind kind = EngineKind::Jit;
    parseEngine(a->engine, &kind);
    BackendUse use;
    use.tiered = true; // the first answers from -O0 code, the rest from -O3 once it is ready
    auto backend = makeBackend(c->scene, kind, use);
    if (a->precision == "f32")
      return runQueries(Engine<float>{backend->table()}, *a);
    return runQueries(Engine<double>{backend->table()}, *a);
  };
}

} // namespace csgc::driver
