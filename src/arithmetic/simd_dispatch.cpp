#include "ovm/arithmetic/simd_dispatch.hpp"

#include "ovm/arithmetic/simd_math.hpp"
#include "ovm/arithmetic/simd_pair.hpp"

namespace ovm::simd {

std::string isa_name(Isa isa) {
  switch (isa) {
    case Isa::automatic:
      return "automatic";
    case Isa::generic:
      return "generic";
    case Isa::avx2:
      return "avx2";
    case Isa::avx512:
      return "avx512";
  }
  return "automatic";
}

bool isa_supported(Isa isa) {
  if (isa == Isa::automatic || isa == Isa::generic) return true;
#if defined(OVM_SIMD_SSE2)
  static const bool avx2 = (__builtin_cpu_init(), __builtin_cpu_supports("avx2"));
  static const bool avx512 = (__builtin_cpu_init(), __builtin_cpu_supports("avx512f") &&
                                                        __builtin_cpu_supports("avx512dq"));
  return isa == Isa::avx2 ? avx2 : avx512;
#else
  return false;
#endif
}

Isa resolve_isa(Isa isa) {
  if (isa == Isa::automatic) {
    for (Isa widest : {Isa::avx512, Isa::avx2}) {
      if (isa_supported(widest)) return widest;
    }
    return Isa::generic;
  }
  return isa_supported(isa) ? isa : Isa::generic;
}

#if defined(OVM_SIMD_SSE2)
// Compiled for AVX2 with every template on the pair inlined (see CMakeLists.txt on -Wpsabi).
[[gnu::noinline, gnu::flatten]] OVM_TARGET_AVX2 __m256d detail::exp_wide(__m256d x) {
  return exp_wide_body(x);
}
[[gnu::noinline, gnu::flatten]] OVM_TARGET_AVX512 __m512d detail::exp_wide(__m512d x) {
  return exp_wide_body(x);
}
#endif

}  // namespace ovm::simd
