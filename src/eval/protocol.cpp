#include "eval/protocol.h"

#include "core/error.h"
#include "eval/group.h"
#include "eval/pfc.h"
#include "eval/tif.h"

namespace troupe::eval {

namespace {

// aioz-ai/GCD:eval as released (§3.1, §3.3 A, §4): buggy kinetic extractor at Δt = 1/30 on global
// positions, whole sequences, val+test ground truth, order-5/σ-2.12 beats, zero scores dropped.
Protocol gcd() {
  Protocol p;
  p.name = "gcd";
  p.summary = "aioz-ai/GCD eval scripts: buggy kinetic acceleration, dt 1/30, whole sequences, val+test GT";
  p.kinetic = {1.0 / 30.0, 2, true};
  p.reference_split = "val+test";
  p.mmc = BeatConvention::kFact;
  p.drop_zero_scores = true;
  return p;
}

// Bailando's single-dancer protocol (§3.1, §3.3 B) on 30 fps data: root zeroed at frame 0, buggy
// extractor at its hard-coded Δt = 1/60, generated motion cut to 20 s, all data as ground truth.
Protocol bailando() {
  Protocol p;
  p.name = "bailando";
  p.summary = "Bailando metrics_new.py: root zeroed, buggy kinetic acceleration, dt 1/60, 20 s cap, all-data GT";
  p.kinetic = {1.0 / 60.0, 2, true};
  p.zero_root_at_first_frame = true;
  p.generated_max_frames = static_cast<int64_t>(20 * p.fps);
  p.reference_split = "all";
  p.mmc = BeatConvention::kBailando;
  return p;
}

// Our recommendation (§8): fixed acceleration, fps-correct Δt, 150-frame windows for generated and
// ground truth alike, test-split ground truth, FACT beats with GCD's 30 fps constants.
Protocol clean() {
  Protocol p;
  p.name = "clean";
  p.summary = "fixed kinetic acceleration, dt 1/fps, 150-frame windows for generated and GT alike, test GT";
  p.kinetic = {1.0 / p.fps, 2, false};
  p.chunk_frames = 150;
  p.chunk_stride = 150;
  p.reference_split = "test";
  p.mmc = BeatConvention::kFact;
  return p;
}

nlohmann::json capsules_json() {
  auto capsules = nlohmann::json::array();
  for (const auto& c : smpl_bone_capsules())
    capsules.push_back({{"parent", c.parent}, {"child", c.child}, {"radius", c.radius}});
  return capsules;
}

nlohmann::json tif_json(const Protocol& p) {
  nlohmann::json tif = {{"default_normalisation", "unordered_pairs_per_frame"}};
  if (p.tif_mesh) {
    tif["body"] = "SMPL mesh, betas 0, triangle-triangle intersection";
    tif["smpl_model"] = p.tif_mesh->path;
    tif["vertices"] = p.tif_mesh->num_vertices();
    tif["triangles"] = p.tif_mesh->faces.size(0);
  } else {
    tif["body"] = "capsule per SMPL bone";
    tif["capsules"] = capsules_json();
  }
  return tif;
}

}  // namespace

std::vector<std::string> protocol_names() { return {"clean", "gcd", "bailando"}; }

Protocol protocol_named(const std::string& name) {
  if (name == "gcd") return gcd();
  if (name == "bailando") return bailando();
  if (name == "clean") return clean();
  throw Error("protocol '" + name + "': unknown (expected clean, gcd or bailando)");
}

nlohmann::json to_json(const Protocol& p) {
  return {
      {"name", p.name},
      {"summary", p.summary},
      {"fps", p.fps},
      {"kinetic",
       {{"frame_time", p.kinetic.frame_time},
        {"sliding_window", p.kinetic.window},
        {"buggy_acceleration", p.kinetic.buggy_acceleration},
        {"zero_root_at_first_frame", p.zero_root_at_first_frame},
        {"std_epsilon", p.std_epsilon}}},
      {"geometric",
       {{"humerus_length", kHumerusLength},
        {"shoulder_width", kShoulderWidth},
        {"hip_width", kHipWidth},
        {"frame_time", kGeometricFrameTime}}},
      {"clips",
       {{"chunk_frames", p.chunk_frames},
        {"chunk_stride", p.chunk_stride},
        {"generated_max_frames", p.generated_max_frames},
        {"reference_split", p.reference_split}}},
      {"beats",
       {{"mmc", p.mmc == BeatConvention::kFact ? "fact" : "bailando"},
        {"fact", {{"order", p.fact_beats.order}, {"sigma_frames", p.fact_beats.sigma}}},
        {"bailando",
         {{"smoothing_sigma_frames", p.bailando_beats.smoothing_sigma}, {"sigma_frames", p.bailando_beats.sigma}}}}},
      {"group",
       {{"frame_time", p.group_frame_time},
        {"gmr_sliding_window", gmr_kinetic_options(p.group_frame_time).window},
        {"gmc_sliding_window", gmc_kinetic_options(p.group_frame_time).window},
        {"drop_zero_scores", p.drop_zero_scores}}},
      {"pfc", {{"frame_time", kPfcFrameTime}, {"scale", kPfcScale}}},
      {"tif", tif_json(p)},
      {"extras",
       {{"close_distance", p.close_distance},
        {"freezing_speed", p.freezing.speed},
        {"freezing_min_frames", p.freezing.min_frames},
        {"stage_half_width", p.stage.half_width},
        {"stage_half_depth", p.stage.half_depth}}},
  };
}

}  // namespace troupe::eval
