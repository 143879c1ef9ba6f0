// packet_block.h: the block of pixels whose rays go into one packet.
//
// Header-only, so that the benchmarks that trace packets as the renderer
// does (bench/scale_bench.cpp, bench/jit/jit_bench.cpp) take the same
// blocks without linking the renderer.
#pragma once

namespace csgc::render {

// bw x bh pixels, bw * bh the largest power of two <= perPacket, as square
// as that allows, wider on ties: 4 x 4 for 16, 4 x 2 for 8, 2 x 2 for 4,
// 2 x 1 for 2, 1 x 1 for 1 (and for perPacket < 1).
struct PacketBlock {
  int w = 1, h = 1;
};
inline PacketBlock packetBlock(int perPacket) {
  PacketBlock b;
  while (2 * b.w * b.h <= perPacket)
    (b.w <= b.h ? b.w : b.h) *= 2;
  return b;
}

} // namespace csgc::render
