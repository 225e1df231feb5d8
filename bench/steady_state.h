#pragma once
// Warm-up for training-step benchmarks: a training run takes thousands of steps, so what counts
// is a step once the heap has stopped growing. The first steps are slower for a reason that has
// nothing to do with their arithmetic: they touch memory the process never had (activations,
// gradients, and in step 1 the optimizer's state, which then occupies pages the activations of
// step 1 had used, so step 2 grows the heap again), and every new page costs a page fault, about
// 14 us on the project's build machine.
#include <sys/resource.h>

#include <algorithm>
#include <cstdint>

namespace troupe::bench {

inline int64_t page_faults() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_minflt + usage.ru_majflt;
}

// Runs `step` (untimed) until a call takes at most 1% of the first call's page faults, or
// `limit` calls. Returns the number of calls.
template <typename Step>
int warm_up_until_the_heap_is_steady(const Step& step, int limit = 5) {
  int64_t first = -1;
  for (int calls = 1;; ++calls) {
    const int64_t before = page_faults();
    step();
    const int64_t faults = page_faults() - before;
    if (first < 0) first = faults;
    if ((calls > 1 && faults * 100 <= std::max<int64_t>(first, 100)) || calls == limit) return calls;
  }
}

}  // namespace troupe::bench
