// kernels_isa.h: the inline namespace the kernel templates live in.
//
// The kernels are templates, instantiated in every translation unit that
// uses them. One that compiles them for an instruction set other code may
// not have (host_packets.cpp, with -mavx2 or -mavx512f) names its own
// namespace here, so that its instantiations are symbols of their own and
// the linker never lends them to code built for any host.
#pragma once

#ifndef CSGC_KERNELS_ISA
#define CSGC_KERNELS_ISA portable
#endif
