// colors.h: colour names and hex colours for color("name").
//
// OpenSCAD accepts the 147 SVG 1.1 colour keywords, case-insensitively, plus
// "transparent", and hex colours "#rgb", "#rgba", "#rrggbb", "#rrggbbaa".
#pragma once

#include "compiler/check/solid_tree.h"

#include <optional>
#include <string_view>

namespace csgc::check {

// The colour a name or hex string stands for (channels in 0..1), or nullopt.
std::optional<Rgba> lookupColor(std::string_view spec);

// How many colour keywords lookupColor knows (not counting "transparent").
int namedColorCount();

} // namespace csgc::check
