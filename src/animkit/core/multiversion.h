#pragma once
// Run-time selection of wide vectors for hot loops: GCC builds a function marked
// ANIMKIT_CLONES for x86-64-v4 (AVX-512), x86-64-v3 (AVX2 + FMA) and baseline x86-64 and picks
// one at load time from the CPU's features, so one binary runs on any x86-64 machine and uses
// 512-bit vectors where they exist (never -march=native). Elsewhere (clang, other CPUs, or
// -DANIMKIT_NO_MULTIVERSION) it expands to nothing.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(ANIMKIT_NO_MULTIVERSION)
#define ANIMKIT_CLONES __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#else
#define ANIMKIT_CLONES
#endif

// Explicit AVX-512 kernels (intrinsics in functions with a target attribute), chosen at run time
// with cpu_has_avx512() — which checks F/BW/DQ/VL and FMA, and through __builtin_cpu_supports the
// OS's zmm state. GCC and clang on x86-64.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(ANIMKIT_NO_MULTIVERSION)
#define ANIMKIT_HAVE_AVX512_KERNELS 1
#define ANIMKIT_TARGET_AVX512 __attribute__((target("avx512f,avx512bw,avx512dq,avx512vl,fma")))
namespace animkit {
inline bool cpu_has_avx512() {
  static const bool yes = [] {
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
           __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("fma");
  }();
  return yes;
}
}  // namespace animkit
#endif
