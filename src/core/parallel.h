#pragma once
// Runs independent work items (dataset sequences) on a few threads. Items are handed out in
// order; each item's results must go to its own slot, so the outcome does not depend on timing.
#include <cstddef>
#include <functional>

namespace troupe {

// Calls work(i) for i in [0, count) on `threads` threads (at least one), then `progress(done,
// count)` after each item, one call at a time. The first exception thrown by `work` stops the
// hand-out of new items and is rethrown here once every thread has finished.
void parallel_for_each(size_t count, int threads, const std::function<void(size_t)>& work,
                       const std::function<void(size_t, size_t)>& progress = nullptr);

}  // namespace troupe
