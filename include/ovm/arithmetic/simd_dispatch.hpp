// Which pair type (simd_pair.hpp) the path kernel runs on, chosen at run time: the kernel is
// compiled once for the build's default pair ("generic": SSE2 on x86-64, AVX2 in a -mavx2
// build, the portable struct elsewhere) and, on x86-64, once more for AVX2 and for AVX-512
// pairs in functions compiled for those instruction sets (OVM_TARGET_AVX2, OVM_TARGET_AVX512),
// which run only where the CPU has them. Every pair operation is IEEE lane by lane and never
// fused, so all variants give the same bits on every path.
#pragma once

#include <string>

namespace ovm::simd {

enum class Isa { automatic, generic, avx2, avx512 };  // avx512: AVX-512 F and DQ

std::string isa_name(Isa isa);  // "automatic", "generic", "avx2", "avx512"

// Whether this machine runs the kernel on `isa` (automatic and generic: always).
bool isa_supported(Isa isa);

// The variant that runs for `isa`: automatic is the widest the CPU has, and a variant the CPU
// lacks is replaced by generic.
Isa resolve_isa(Isa isa);

}  // namespace ovm::simd
