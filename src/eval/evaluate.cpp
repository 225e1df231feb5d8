#include "eval/evaluate.h"

#include <algorithm>
#include <limits>
#include <numeric>
#include <string>

#include "core/error.h"
#include "eval/frechet.h"
#include "eval/group.h"
#include "eval/mesh_tif.h"
#include "eval/pfc.h"
#include "eval/tif.h"
#include "motion/contacts.h"

namespace troupe::eval {
using nlohmann::json;
using torch::indexing::Slice;

namespace {

// One scored window of a clip: beats already in the window's frames.
struct Chunk {
  torch::Tensor joints;  // (C, L, 24, 3) float64, Z-up
  bool has_music = false;
  std::vector<int64_t> beats;  // music beat frames within the window
  torch::Tensor trajectory;    // (C, L, 2) or undefined
  motion::SmplMotion smpl;     // (C, L, 24, 3) and (C, L, 3), or undefined
  torch::Tensor contacts;      // (C, L, 4)
};

void validate(const GroupClip& clip, const std::string& what) {
  const auto& j = clip.joints;
  if (!j.defined() || j.dim() != 4 || j.size(0) < 1 || j.size(2) != 24 || j.size(3) != 3)
    throw Error(what + ": expected joints (C, T, 24, 3)");
  if (j.size(1) < 3) throw Error(what + ": needs at least 3 frames");
  const auto& r = clip.requested_trajectory;
  if (r.defined() && (r.dim() != 3 || r.size(0) != j.size(0) || r.size(1) != j.size(1) || r.size(2) != 2))
    throw Error(what + ": requested trajectory must be (C, T, 2) like the joints");
  const auto& s = clip.smpl;
  const std::vector<int64_t> trans_shape = {j.size(0), j.size(1), 3};
  if (s.poses.defined() && (s.poses.sizes() != j.sizes() || !s.trans.defined() || s.trans.sizes() != trans_shape))
    throw Error(what + ": SMPL poses must be (C, T, 24, 3) and trans (C, T, 3) like the joints");
  const std::vector<int64_t> contacts_shape = {j.size(0), j.size(1), 4};
  if (clip.contacts.defined() && clip.contacts.sizes() != contacts_shape)
    throw Error(what + ": foot contacts must be (C, T, 4) like the joints");
}

// Windows of chunk_frames every chunk_stride frames (a shorter clip is one window), after the
// cap on generated clips; chunk_frames = 0 keeps whole clips.
struct Windows {
  int64_t frames = 0;  // after the cap
  int64_t length = 0, stride = 0;
};

Windows windows_of(int64_t frames, const Protocol& p, bool generated) {
  Windows w;
  const bool capped = generated && p.generated_max_frames > 0;
  w.frames = capped ? std::min(frames, p.generated_max_frames) : frames;
  w.length = p.chunk_frames > 0 ? std::min(p.chunk_frames, w.frames) : w.frames;
  w.stride = p.chunk_stride > 0 ? p.chunk_stride : w.length;
  return w;
}

std::vector<Chunk> chunks_of(const std::vector<GroupClip>& clips, const Protocol& p, bool generated) {
  const std::string what = generated ? "generated" : "reference";
  std::vector<Chunk> chunks;
  for (size_t i = 0; i < clips.size(); ++i) {
    const auto& clip = clips[i];
    validate(clip, what + " clip " + std::to_string(i));
    const Windows w = windows_of(clip.joints.size(1), p, generated);
    const auto beats = beat_frames(clip.music_beat_times, p.fps, w.frames);
    const auto contacts = clip.contacts.defined() ? clip.contacts : motion::foot_contacts(clip.joints);
    for (int64_t start = 0; start + w.length <= w.frames; start += w.stride) {
      const auto frames = Slice(start, start + w.length);
      Chunk c;
      c.joints = clip.joints.index({Slice(), frames}).to(torch::kFloat64);
      c.has_music = !clip.music_beat_times.empty();
      for (int64_t b : beats)
        if (b >= start && b < start + w.length) c.beats.push_back(b - start);
      if (clip.requested_trajectory.defined()) c.trajectory = clip.requested_trajectory.index({Slice(), frames});
      if (clip.smpl.poses.defined())
        c.smpl = {clip.smpl.poses.index({Slice(), frames}), clip.smpl.trans.index({Slice(), frames})};
      c.contacts = contacts.index({Slice(), frames});
      chunks.push_back(std::move(c));
    }
  }
  return chunks;
}

json mean_or_null(const std::vector<double>& values) {
  if (values.empty()) return nullptr;
  return std::accumulate(values.begin(), values.end(), 0.0) / static_cast<double>(values.size());
}

// Clip-level means; GCD's `if score:` rule optionally drops clips scoring exactly 0 (§3.3, §4.2).
json mean_of_clip_scores(std::vector<double> scores, bool drop_zero) {
  if (drop_zero) scores.erase(std::remove(scores.begin(), scores.end(), 0.0), scores.end());
  return mean_or_null(scores);
}

torch::Tensor single_dancer_yup(const Chunk& c, const Protocol& p) {
  auto yup = motion::zup_to_yup_points(c.joints);
  if (p.zero_root_at_first_frame) yup = yup - yup.index({Slice(), Slice(0, 1), Slice(0, 1)});
  return yup;
}

json comparison_json(const FeatureComparison& c) {
  return {{"fid", c.frechet},
          {"div", c.diversity_generated},
          {"div_reference", c.diversity_reference},
          {"generated_samples", c.generated_samples},
          {"reference_samples", c.reference_samples},
          {"singular_covariance", c.singular_covariance}};
}

// One feature row block per chunk, e.g. (C, 72) per-dancer kinetic vectors.
template <typename Extract>
std::vector<torch::Tensor> per_chunk(const std::vector<Chunk>& chunks, Extract&& extract) {
  std::vector<torch::Tensor> rows;
  for (const auto& c : chunks) rows.push_back(extract(c));
  return rows;
}

// The single-dancer kinetic vectors of each chunk under the protocol, (C, 72) each.
std::vector<torch::Tensor> dancer_kinetic_features(const std::vector<Chunk>& chunks, const Protocol& p) {
  return per_chunk(chunks, [&](const Chunk& c) { return kinetic_features(single_dancer_yup(c, p), p.kinetic); });
}

json feature_metrics(const std::vector<Chunk>& generated, const std::vector<Chunk>& reference,
                     const std::vector<torch::Tensor>& generated_kinetic,
                     const std::vector<torch::Tensor>& reference_kinetic, const Protocol& p) {
  const auto geometric = [&](const Chunk& c) { return geometric_features(single_dancer_yup(c, p)); };
  const auto group = [&](const Chunk& c) {
    return group_kinetic_features(motion::zup_to_yup_points(c.joints), p.group_frame_time).unsqueeze(0);
  };
  const auto compare = [&](const std::vector<torch::Tensor>& g, const std::vector<torch::Tensor>& r) {
    return comparison_json(compare_feature_sets(torch::cat(g), torch::cat(r), p.std_epsilon));
  };
  return {{"kinetic", compare(generated_kinetic, reference_kinetic)},
          {"geometric", compare(per_chunk(generated, geometric), per_chunk(reference, geometric))},
          {"gmr", compare(per_chunk(generated, group), per_chunk(reference, group))}};
}

json beat_metrics(const std::vector<Chunk>& chunks, const Protocol& p) {
  std::vector<double> fact, bailando;
  for (const auto& c : chunks) {
    if (!c.has_music) continue;
    double f = 0, b = 0;
    for (int64_t d = 0; d < c.joints.size(0); ++d) {
      f += beat_alignment_fact(c.joints[d], c.beats, p.fact_beats);
      b += beat_alignment_bailando(c.joints[d], c.beats, p.bailando_beats);
    }
    fact.push_back(f / c.joints.size(0));
    bailando.push_back(b / c.joints.size(0));
  }
  const auto fact_score = mean_of_clip_scores(fact, p.drop_zero_scores);
  const auto bailando_score = mean_of_clip_scores(bailando, p.drop_zero_scores);
  return {{"mmc", p.mmc == BeatConvention::kFact ? fact_score : bailando_score},
          {"beat_align_fact", fact_score},
          {"beat_align_bailando", bailando_score},
          {"clips_with_music", fact.size()}};
}

// TIF's per-frame colliding pairs with the protocol's body.
torch::Tensor colliding_pairs(const Chunk& c, const Protocol& p) {
  if (!p.tif_mesh) return colliding_pairs_per_frame(c.joints);
  if (!c.smpl.poses.defined()) throw Error("TIF with an SMPL mesh needs SMPL poses; a clip has joints only");
  return mesh_colliding_pairs_per_frame(*p.tif_mesh, c.smpl);
}

// CoDancers' GMC needs the reference's per-dancer kinetic statistics.
json gmc_codancers_metric(const std::vector<Chunk>& chunks, const std::vector<torch::Tensor>& dancer_kinetic,
                          const ReferenceStatistics& reference_kinetic) {
  std::vector<double> scores;
  for (size_t i = 0; i < chunks.size(); ++i) {
    if (chunks[i].joints.size(0) < 2) continue;
    scores.push_back(group_motion_correlation_codancers(dancer_kinetic[i], reference_kinetic));
  }
  return {{"gmc_codancers", mean_or_null(scores)}};
}

json group_interaction_metrics(const std::vector<Chunk>& chunks, const Protocol& p) {
  std::vector<double> gmc, tif_a, tif_b, tif_c, tif_d, close, fidelity_mean, fidelity_max;
  double minimum_distance = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < chunks.size(); ++i) {
    const auto& c = chunks[i];
    if (c.joints.size(0) < 2) continue;
    gmc.push_back(group_motion_correlation(motion::zup_to_yup_points(c.joints), p.group_frame_time));
    const auto tif = tif_scores(colliding_pairs(c, p), c.joints.size(0));
    tif_a.push_back(tif.ordered_pairs_per_frame);
    tif_b.push_back(tif.unordered_pairs_per_frame);
    tif_c.push_back(tif.pair_slot_fraction);
    tif_d.push_back(tif.frames_with_collision);
    const auto spacing = root_spacing(c.joints, p.close_distance);
    minimum_distance = std::min(minimum_distance, spacing.minimum_distance);
    close.push_back(spacing.close_frame_fraction);
  }
  for (const auto& c : chunks) {
    if (!c.trajectory.defined()) continue;
    const auto f = formation_fidelity(c.joints, c.trajectory);
    fidelity_mean.push_back(f.mean_distance);
    fidelity_max.push_back(f.max_distance);
  }
  return {
      {"gmc", mean_of_clip_scores(gmc, p.drop_zero_scores)},
      {"tif",
       {{"unordered_pairs_per_frame", mean_or_null(tif_b)},
        {"ordered_pairs_per_frame", mean_or_null(tif_a)},
        {"pair_slot_fraction", mean_or_null(tif_c)},
        {"frames_with_collision", mean_or_null(tif_d)}}},
      {"root_spacing",
       {{"minimum_distance", close.empty() ? json(nullptr) : json(minimum_distance)},
        {"close_frame_fraction", mean_or_null(close)}}},
      {"formation_fidelity",
       {{"mean_distance", mean_or_null(fidelity_mean)},
        {"max_distance",
         fidelity_max.empty() ? json(nullptr) : json(*std::max_element(fidelity_max.begin(), fidelity_max.end()))}}},
      {"group_clips", gmc.size()}};
}

json physical_metrics(const std::vector<Chunk>& chunks, const Protocol& p) {
  std::vector<torch::Tensor> pfc, left, right, planted, frozen, speeds, accelerations, off_stage;
  auto freezing = p.freezing;
  freezing.fps = p.fps;
  for (const auto& c : chunks) {
    pfc.push_back(physical_foot_contact(c.joints));
    const auto skating = foot_skating_ratio(c.joints);
    left.push_back(skating.left);
    right.push_back(skating.right);
    planted.push_back(motion::planted_foot_speeds(c.joints, c.contacts, p.fps));
    frozen.push_back(freezing_rate(c.joints, freezing));
    const FloorMotion floor = floor_motion(c.joints, p.fps, p.stage);
    speeds.push_back(floor.speeds.flatten());
    accelerations.push_back(floor.accelerations.flatten());
    off_stage.push_back(floor.off_stage.flatten().to(torch::kFloat64));
  }
  const auto all = [](const std::vector<torch::Tensor>& v) { return torch::cat(v); };
  const auto mean = [&all](const std::vector<torch::Tensor>& v) { return all(v).mean().item<double>(); };
  const auto quantile = [&all](const std::vector<torch::Tensor>& v, double q) {
    return torch::quantile(all(v), q).item<double>();
  };
  const double l = mean(left), r = mean(right);
  const auto planted_speeds = all(planted);
  return {{"pfc", mean(pfc)},
          {"foot_skating",
           {{"left", l},
            {"right", r},
            {"mean", 0.5 * (l + r)},
            {"planted_speed_mps", planted_speeds.numel() > 0 ? json(planted_speeds.mean().item<double>()) : json(nullptr)}}},
          {"floor_motion",
           {{"speed_median_mps", quantile(speeds, 0.5)},
            {"speed_p90_mps", quantile(speeds, 0.9)},
            {"mean_acceleration_mps2", mean(accelerations)},
            {"off_stage_fraction", mean(off_stage)}}},
          {"freezing_rate", mean(frozen)}};
}

// Metrics of the generated chunks alone: beats, the group's interaction, physics.
json metrics_without_reference(const std::vector<Chunk>& generated, const Protocol& protocol) {
  json metrics = beat_metrics(generated, protocol);
  metrics.update(group_interaction_metrics(generated, protocol));
  metrics.update(physical_metrics(generated, protocol));
  return metrics;
}

}  // namespace

int64_t scored_windows(int64_t frames, const Protocol& protocol, bool generated) {
  const Windows w = windows_of(frames, protocol, generated);
  return w.length > 0 ? (w.frames - w.length) / w.stride + 1 : 0;
}

json evaluate(const std::vector<GroupClip>& generated, const std::vector<GroupClip>& reference,
              const Protocol& protocol) {
  torch::NoGradGuard no_grad;
  const auto gen = chunks_of(generated, protocol, true);
  const auto ref = chunks_of(reference, protocol, false);
  if (gen.size() < 2 || ref.size() < 2)
    throw Error("evaluate: needs at least 2 generated and 2 reference clips (after chunking)");
  const auto gen_kinetic = dancer_kinetic_features(gen, protocol);
  const auto ref_kinetic = dancer_kinetic_features(ref, protocol);
  json metrics = feature_metrics(gen, ref, gen_kinetic, ref_kinetic, protocol);
  metrics.update(metrics_without_reference(gen, protocol));
  metrics.update(
      gmc_codancers_metric(gen, gen_kinetic, reference_statistics(torch::cat(ref_kinetic), protocol.std_epsilon)));
  return {{"protocol", to_json(protocol)},
          {"counts",
           {{"generated_clips", generated.size()},
            {"generated_chunks", gen.size()},
            {"reference_clips", reference.size()},
            {"reference_chunks", ref.size()}}},
          {"metrics", metrics}};
}

json evaluate_without_reference(const std::vector<GroupClip>& generated, const Protocol& protocol) {
  torch::NoGradGuard no_grad;
  const auto gen = chunks_of(generated, protocol, true);
  if (gen.empty()) throw Error("evaluate: needs at least 1 generated clip (after chunking)");
  return {{"protocol", to_json(protocol)},
          {"counts", {{"generated_clips", generated.size()}, {"generated_chunks", gen.size()}}},
          {"metrics", metrics_without_reference(gen, protocol)}};
}

}  // namespace troupe::eval
