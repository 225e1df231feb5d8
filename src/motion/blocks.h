#pragma once
// Converting a whole song's frames at once makes every temporary as long as the song: rotation
// conversions and forward kinematics hold ~16 doubles per joint, 1.3 GB for 12 minutes of 5
// dancers. Converting a block of frames at a time keeps them to a few MB, whatever the length.
#include <torch/torch.h>

#include <algorithm>
#include <cstdint>
#include <vector>

namespace troupe::motion {

constexpr int64_t kFrameBlock = 4096;  // frames (of all dancers together) converted at once

// f(begin, count) for consecutive blocks of at most kFrameBlock of rows [0, rows), the results
// concatenated along dimension 0; f(0, 0) when there are none.
template <class F>
torch::Tensor in_frame_blocks(int64_t rows, F&& f) {
  if (rows == 0) return f(0, 0);
  std::vector<torch::Tensor> blocks;
  for (int64_t begin = 0; begin < rows; begin += kFrameBlock) blocks.push_back(f(begin, std::min(kFrameBlock, rows - begin)));
  return torch::cat(blocks);
}

}  // namespace troupe::motion
