#pragma once
// Sets libtorch's thread count for a test's scope and restores it after.
#include <torch/torch.h>

namespace troupe::testing {

class ThreadCount {
 public:
  explicit ThreadCount(int count) : before_(torch::get_num_threads()) { torch::set_num_threads(count); }
  ~ThreadCount() { torch::set_num_threads(before_); }
  ThreadCount(const ThreadCount&) = delete;
  ThreadCount& operator=(const ThreadCount&) = delete;

 private:
  int before_;
};

}  // namespace troupe::testing
