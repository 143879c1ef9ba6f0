// interp_backend.h: the reference interpreter behind the C ABI table.
#pragma once

#include "compiler/ir/backend.h"
#include "compiler/ir/scene_ir.h"

#include <memory>

namespace csgc {

// Packet widths the interpreter states in its table (it loops over the lanes;
// the widths match what the JIT uses on AVX-512 hosts, so callers size their
// packets the same way for either backend).
constexpr int kInterpPacketWidthF64 = 8;
constexpr int kInterpPacketWidthF32 = 16;

// A backend that owns an Interpreter<float> and an Interpreter<double> of the
// scene and fills every entry of csgc_scene; its packets have the given
// widths (the JIT's own when it answers for a JIT entry point it could not
// compile, so that callers' packets stay the size they were told).
std::unique_ptr<Backend> makeInterpreterBackend(const ir::Scene &scene, int widthF64 = kInterpPacketWidthF64,
                                                int widthF32 = kInterpPacketWidthF32);

} // namespace csgc
