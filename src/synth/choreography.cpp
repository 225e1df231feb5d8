#include "synth/choreography.h"

#include <string>

#include "core/error.h"
#include "synth/dancer.h"
#include "synth/floor_path.h"

// The entry point: checks the spec and the path, then hands them to the dancer (synth/dancer.h).
namespace troupe::synth {
namespace {

void validate(const ChoreographySpec& spec, const torch::Tensor& path, const torch::Tensor& facing) {
  const std::string what = "choreography: ";
  if (spec.frames < 2) throw Error(what + "need at least 2 frames");
  if (!(spec.fps > 0)) throw Error(what + "fps must be positive");
  if (spec.beats_per_bar < 1) throw Error(what + "beats_per_bar must be at least 1");
  if (spec.beat_times.size() < 2) throw Error(what + "need at least 2 beat times");
  for (size_t i = 1; i < spec.beat_times.size(); ++i)
    if (!(spec.beat_times[i] > spec.beat_times[i - 1])) throw Error(what + "beat times must be strictly ascending");
  if (path.dim() != 2 || path.size(0) != spec.frames || path.size(1) != 2)
    throw Error(what + "path must be (frames, 2) = (" + std::to_string(spec.frames) + ", 2)");
  if (facing.dim() != 1 || facing.size(0) != spec.frames)
    throw Error(what + "facing must be (frames) = (" + std::to_string(spec.frames) + ")");
}

}  // namespace

motion::SmplMotion choreograph_dancer(const ChoreographySpec& spec, const torch::Tensor& path,
                                      const torch::Tensor& facing) {
  validate(spec, path, facing);
  return choreography::dance(spec, choreography::read_path(path, facing, spec.fps));
}

}  // namespace troupe::synth
