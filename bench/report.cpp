// report.cpp: the bench results as a table and as JSON.
#include "bench/bench.h"
#include "bench/rays.h"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <cmath>

namespace csgc::bench {

namespace {
std::string rate(double r) {
  if (r >= 1e6)
    return fmt::format("{:.2f}M", r / 1e6);
  if (r >= 1e3)
    return fmt::format("{:.1f}k", r / 1e3);
  return fmt::format("{:.0f}", r);
}
// JSON has no infinity or NaN: null stands for them.
nlohmann::json number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }
} // namespace

std::string formatTable(const std::vector<SceneResult> &scenes) {
  std::string s;
  for (const SceneResult &r : scenes) {
    s += fmt::format("scene {}: {} leaves, {} parts, {} nodes, extent {:.4g}, {} rays "
                     "({} / {} well-conditioned in f64 / f32)\n",
                     r.name, r.leaves, r.parts, r.nodes, r.extent, r.rays, r.good64, r.good32);
    s += fmt::format("  code: {} object bytes, jit compile {:.0f} ms; work per ray (interpreter walk): "
                     "{:.2f} boxes, {:.2f} leaves, {:.2f} parts; jit-f64 / interp-f64 = {:.2f}x\n",
                     r.objectBytes, r.compileMs, r.boxesPerRay, r.leavesPerRay, r.partsPerRay,
                     r.specializationGain);
    for (const std::string &note : r.notes)
      s += "  note: " + note + "\n";
    s += fmt::format("  {:<20} {:>9} {:>9} {:>10} {:>10} {:>10} {:>10} {:>9} {:>4} {:>7}  {}\n", "method",
                     "rays/s 1t", "rays/s", "err med", "err p99", "err max", "max rel", "hit/miss", "nan", "steps",
                     "worst ray (family: t vs t_ref)");
    for (const MethodResult &m : r.methods)
      s += fmt::format("  {:<20} {:>9} {:>9} {:>10.2e} {:>10.2e} {:>10.2e} {:>10.2e} {:>9.2e} {:>4} {:>7}  {}\n",
                       m.name, rate(m.raysPerS1t), rate(m.raysPerS), m.errMedian, m.errP99, m.errMax, m.errMaxRel,
                       m.hitmiss, m.nan, m.stepsPerRay > 0 ? fmt::format("{:.1f}", m.stepsPerRay) : std::string("-"),
                       m.worstRay >= 0 ? fmt::format("#{} {}: {:.9g} vs {:.9g}", m.worstRay, m.worstFamily, m.worstT,
                                                     m.worstRef)
                                       : std::string("-"));
    s += "\n";
  }
  return s;
}

std::string formatLegend() {
  std::string s;
  s += fmt::format("errors: |t - t_ref| / extent (max rel: / max(|t_ref|, extent)) on well-conditioned rays both engines hit (reference: "
                   "long double interpreter; a ray counts when |n.d| >= {:g} at its hit and origin shifts of "
                   "{:g} (f64) / {:g} (f32) of the extent change neither hit/miss nor t by more than {:g} times "
                   "the shift)\n",
                   kMinCosine, kDeltaF64, kDeltaF32, kMaxGrowth);
  return s;
}

std::string toJson(const std::vector<SceneResult> &scenes, const BenchOptions &opt) {
  nlohmann::json root;
  root["scenes"] = nlohmann::json::array();
  for (const SceneResult &r : scenes) {
    nlohmann::json sj;
    sj["name"] = r.name;
    sj["leaves"] = r.leaves;
    sj["parts"] = r.parts;
    sj["nodes"] = r.nodes;
    sj["rays"] = r.rays;
    sj["well_conditioned_f64"] = r.good64;
    sj["well_conditioned_f32"] = r.good32;
    sj["extent"] = number(r.extent);
    sj["object_bytes"] = r.objectBytes;
    sj["compile_ms"] = number(r.compileMs);
    sj["boxes_per_ray"] = number(r.boxesPerRay);
    sj["leaves_per_ray"] = number(r.leavesPerRay);
    sj["parts_per_ray"] = number(r.partsPerRay);
    sj["jit_over_interp_f64"] = number(r.specializationGain);
    sj["notes"] = r.notes;
    sj["methods"] = nlohmann::json::array();
    for (const MethodResult &m : r.methods) {
      nlohmann::json mj;
      mj["name"] = m.name;
      mj["precision"] = m.precision;
      mj["rays_per_s_1t"] = number(m.raysPerS1t);
      mj["rays_per_s"] = number(m.raysPerS);
      mj["err_median"] = number(m.errMedian);
      mj["err_p99"] = number(m.errP99);
      mj["err_max"] = number(m.errMax);
      mj["err_max_rel"] = number(m.errMaxRel);
      if (m.worstRay >= 0)
        mj["worst"] = {{"ray", m.worstRay}, {"family", m.worstFamily}, {"t", number(m.worstT)},
                       {"t_ref", number(m.worstRef)}};
      mj["hitmiss"] = number(m.hitmiss);
      mj["nan"] = m.nan;
      mj["compared"] = m.compared;
      if (m.stepsPerRay > 0) {
        mj["steps_per_ray"] = number(m.stepsPerRay);
        mj["capped"] = m.capped;
      }
      sj["methods"].push_back(mj);
    }
    root["scenes"].push_back(sj);
  }
  root["options"] = {{"rays", opt.rays}, {"threads", opt.threads}, {"seed", opt.seed}, {"fma", opt.fma}};
  return root.dump(2) + "\n";
}

} // namespace csgc::bench
