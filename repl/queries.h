// queries.h: the REPL's answers to `ray`, `all`, `inside`, `dist`, `bounds`,
// as text, from a backend's C ABI table (and the interpreter where the table
// has no entry point, as for `inside`).
#pragma once

#include "runtime/csgc.h"

#include <functional>
#include <string>
#include <vector>

namespace csgc::repl {

// "0 sphere <repl>:1:1": a leaf id with its kind and source position.
using LeafLabel = std::function<std::string(int leaf)>;

// The shortest text that reads back to the same value ("3", "0.1", "inf");
// -0 is shown as 0.
std::string formatNumber(double v);
std::string formatNumber(float v);
std::string formatNumber(long double v);

// Normalizes d (scaled first so no square overflows); false when d is zero
// or not finite.
template <class T> bool normalizeDirection(T d[3]);

// `ray`: "t=3 point=(0, 0, 2) normal=(0, 0, 1) entering leaf=0 sphere <repl>:1:1",
// or "t=inf" on a miss. `all`: "crossings=N" then one such line per crossing,
// indented. d must be unit length.
template <class T>
std::string rayAnswer(const csgc_scene &scene, const T o[3], const T d[3], bool all, const LeafLabel &label);

// `inside`: "inside leaves: 0 sphere <repl>:1:1" / "outside leaves: none".
std::string insideAnswer(bool inside, const std::vector<int> &leaves, const LeafLabel &label);

// `bounds`: "bounds lo=(-1, -1, -1) hi=(1, 1, 1)" (inf where unbounded), or
// "bounds empty".
std::string boundsAnswer(const csgc_scene &scene);

extern template bool normalizeDirection<float>(float[3]);
extern template bool normalizeDirection<double>(double[3]);
extern template std::string rayAnswer<float>(const csgc_scene &, const float[3], const float[3], bool,
                                             const LeafLabel &);
extern template std::string rayAnswer<double>(const csgc_scene &, const double[3], const double[3], bool,
                                              const LeafLabel &);

} // namespace csgc::repl
