#pragma once
// Named evaluation protocols (metrics.md §7, §8): every constant that changes a number lives here,
// and the whole struct is written into each report.
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "eval/beat_alignment.h"
#include "eval/features.h"
#include "eval/spacing.h"
#include "motion/smpl_body.h"

namespace troupe::eval {

enum class BeatConvention { kFact, kBailando };

struct Protocol {
  std::string name;
  std::string summary;
  double fps = 30.0;  // frame rate of the joints given to evaluate()

  // Single-dancer kinetic features (FID_k, Div_k), §2.1 and §3.1.
  KineticOptions kinetic;
  bool zero_root_at_first_frame = false;  // Bailando subtracts the frame-0 pelvis (§3.1)
  double std_epsilon = 1e-10;             // §2.3

  // Clips. chunk_frames = 0 scores whole sequences; otherwise generated and reference motions are
  // cut alike into windows of chunk_frames every chunk_stride frames (§5 recommendation).
  int64_t chunk_frames = 0;
  int64_t chunk_stride = 0;
  int64_t generated_max_frames = 0;  // 0: no cap; Bailando cuts generated motion to 20 s
  std::string reference_split;       // the ground-truth split the protocol expects (§5)

  // Beat alignment, §3.3: both conventions are always reported; `mmc` names the one shown as MMC.
  FactBeatOptions fact_beats;
  BailandoBeatOptions bailando_beats;
  BeatConvention mmc = BeatConvention::kFact;

  // Group metrics, §4.1-§4.2 (always GCD's definitions).
  double group_frame_time = 1.0 / 30.0;
  bool drop_zero_scores = false;  // GCD's `if score:` drops clips scoring exactly 0 from MMC/GMC means
  // TIF's body, §4.3: the SMPL mesh when the user supplies a model file, else capsules per bone.
  std::shared_ptr<const motion::SmplBody> tif_mesh;

  // Extras, §9.
  // Metres between pelvises on the floor: a frame is crowded when some pair is closer. Above the
  // 0.5 m that generation keeps, so that paths pressed against that floor limit show.
  double close_distance = 0.55;
  FreezingOptions freezing;
  Stage stage;  // floor motion's off-stage test
};

// "gcd", "bailando" or "clean"; anything else throws troupe::Error.
Protocol protocol_named(const std::string& name);
std::vector<std::string> protocol_names();

nlohmann::json to_json(const Protocol& protocol);

}  // namespace troupe::eval
