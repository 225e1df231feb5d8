#pragma once
// report.json of every generation: is the dance safe and clean, per dancer and for the group?
// Minimum root distance and frames below the threshold, foot skate (horizontal speed of feet
// the model marks as in contact), beat alignment (Bailando's score against the song's beats),
// PFC, how far the roots are from the requested trajectory, and the run's seed, model and timings.
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "generate/pipeline.h"

namespace troupe::generate {

struct ReportContext {
  std::string model_id, song;
  uint64_t seed = 0;
  double close_distance = 0.5;       // metres between roots
  std::vector<int64_t> beat_frames;  // the song's beats at 30 fps
  std::map<std::string, double> seconds;  // wall time per stage, including the pipeline's
  int64_t sampling_steps = 0;             // DDIM steps per window
  double guidance_weight = 0;             // classifier-free guidance
  double eta = 1;                         // DDIM's noise
};

nlohmann::json dance_report(const Dance& dance, const ReportContext& context);

}  // namespace troupe::generate
