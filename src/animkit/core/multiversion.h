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
