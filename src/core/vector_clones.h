#pragma once
// TROUPE_VECTOR_CLONES before a function compiles it three times, for AVX-512, for AVX2 + FMA
// and for baseline x86-64, and the loader picks the clone by the CPU's features. Clones name
// x86-64 feature levels on purpose: an "arch=<cpu>" clone is picked by CPU *model*
// ("arch=haswell" runs on Intel Haswell only). Functions it calls should be inlined into it
// (TROUPE_INLINE) so that they are compiled for each clone's instruction set.
#if defined(__x86_64__)
#define TROUPE_VECTOR_CLONES __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#else
#define TROUPE_VECTOR_CLONES
#endif
#define TROUPE_INLINE [[gnu::always_inline]] inline
