// builtins.h: the functions constant expressions may call.
//
// OpenSCAD's math library (angles in degrees) plus len and concat. Exact
// trigonometry at multiples of 30 and 45 degrees, as OpenSCAD does, so that
// rotate([0, 0, 90]) is an exact quarter turn and not one with 6e-17 terms.
#pragma once

#include "compiler/check/value.h"
#include "compiler/source/diagnostics.h"

#include <optional>
#include <string_view>
#include <vector>

namespace csgc::check {

constexpr Real kPi = 3.141592653589793238462643383279502884L;

Real sinDegrees(Real degrees);
Real cosDegrees(Real degrees);
Real tanDegrees(Real degrees);

bool isBuiltinFunction(std::string_view name);

// Calls builtin `name` on positional arguments; std::nullopt after an error
// has been reported (wrong count or type). The result may be non-finite
// (sqrt(-1)): the caller reports that at the call.
std::optional<Value> callBuiltin(std::string_view name, const std::vector<Value> &args,
                                 SourceRange callRange, DiagnosticSink &diags);

} // namespace csgc::check
