#include "generate/edit.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>

#include "core/error.h"
#include "core/input.h"
#include "audio/slice.h"
#include "control/move.h"
#include "control/path_planner.h"
#include "data/prepare.h"
#include "diffusion/trajectory_diffusion.h"
#include "motion/foot_lock.h"
#include "motion/representation.h"
#include "motion/rotations.h"
#include "motion/skeleton.h"

namespace troupe::generate {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

json read_json_file(const fs::path& path, const std::string& dir) {
  std::ifstream in(path);
  if (!in) fail_file(dir, "not a Troupe output folder: " + path.filename().string() + " is missing");
  const auto j = json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.is_object()) fail_file(path.string(), "not valid JSON");
  return j;
}

// trajectories.json's requested paths -> (C, T, 2).
torch::Tensor requested_paths(const json& trajectories, int64_t dancers, int64_t frames, const std::string& path) {
  const auto& list = trajectories.value("dancers", json::array());
  if (!list.is_array() || static_cast<int64_t>(list.size()) != dancers)
    fail_file(path, "its dancers do not match motion.npz");
  auto xy = torch::empty({dancers, frames, 2}, torch::kFloat64);
  auto a = xy.accessor<double, 3>();
  for (int64_t d = 0; d < dancers; ++d) {
    const auto& points = list[static_cast<size_t>(d)].value("requested_xy", json::array());
    if (!points.is_array() || static_cast<int64_t>(points.size()) != frames)
      fail_file(path, "dancer " + std::to_string(d) + "'s requested path does not match motion.npz's frames");
    for (int64_t t = 0; t < frames; ++t) {
      const auto& p = points[static_cast<size_t>(t)];
      if (!p.is_array() || p.size() != 2 || !p[0].is_number() || !p[1].is_number())
        fail_file(path, "dancer " + std::to_string(d) + "'s requested path has a point that is not [x, y]");
      a[d][t][0] = p[0].get<double>();
      a[d][t][1] = p[1].get<double>();
    }
  }
  return xy;
}

// The frames of a span [begin, end) and of the region it regenerates, the span widened by the
// margin on each side.
struct Frames {
  int64_t begin = 0, end = 0;              // the span
  int64_t region_begin = 0, region_end = 0;  // span and margins
};

std::string seconds_text(double s) {  // "12.5", "5": at most two decimals
  char text[32];
  std::snprintf(text, sizeof text, "%g", std::round(s * 100) / 100);
  return text;
}

// The margin in frames, after checking it is 0 to 0.5 s.
int64_t margin_frames(const EditRequest& request) {
  if (!(request.margin_seconds >= 0 && request.margin_seconds <= 0.5)) throw Error("--margin must be 0 to 0.5 s");
  return std::lround(request.margin_seconds * kFps);
}

Frames span_frames(const EditRequest& request, const control::BeatGrid& grid, int64_t frames) {
  const int64_t margin = margin_frames(request);
  const double duration = static_cast<double>(frames) / kFps;
  const double from = request.from ? grid.time_of(*request.from, "--from") : 0.0;
  const double to = request.to ? grid.time_of(*request.to, "--to") : duration;
  if (from >= duration) throw Error("--from " + seconds_text(from) + " s is outside the dance (" + seconds_text(duration) + " s)");
  if (to > duration + 0.5 / kFps)
    throw Error("--to " + seconds_text(to) + " s is outside the dance (" + seconds_text(duration) + " s)");
  Frames f;
  f.begin = std::clamp<int64_t>(std::lround(from * kFps), 0, frames);
  f.end = std::clamp<int64_t>(std::lround(to * kFps), 0, frames);
  if (f.end <= f.begin) throw Error("the span from " + seconds_text(from) + " s to " + seconds_text(to) + " s is empty");
  f.region_begin = std::max<int64_t>(0, f.begin - margin);
  f.region_end = std::min(frames, f.end + margin);
  return f;
}

std::vector<int64_t> dancers_to_edit(const EditRequest& request, int64_t dancers, const std::string& dir) {
  if (request.dancers.empty()) {
    std::vector<int64_t> all(static_cast<size_t>(dancers));
    for (int64_t d = 0; d < dancers; ++d) all[static_cast<size_t>(d)] = d;
    return all;
  }
  const std::set<int64_t> unique(request.dancers.begin(), request.dancers.end());
  for (const int64_t d : unique) {
    if (d < 0 || d >= dancers)
      fail_file(dir, "--dancers " + std::to_string(d) + ": the dance has dancers 0 to " + std::to_string(dancers - 1));
  }
  return {unique.begin(), unique.end()};
}

// The 151-d channels a part regenerates (the trajectory's are the condition, never sampled).
torch::Tensor part_channels(BodyParts parts) {
  auto channels = torch::zeros({motion::kFrameDim}, torch::kBool);
  if (parts == BodyParts::kBody) return channels.fill_(true);
  if (parts == BodyParts::kLower) {
    channels.narrow(0, motion::kContactsBegin, motion::kContactsEnd - motion::kContactsBegin).fill_(true);
    channels[motion::kRootEnd - 1] = true;  // root height
  }
  for (const int64_t j : joints_of(parts)) channels.narrow(0, motion::kRot6dBegin + 6 * j, 6).fill_(true);
  return channels;
}

// Blend weight per frame: 1 over the span, rising and falling linearly over the margins, 0
// outside them. (T,)
torch::Tensor blend_weights(const Frames& f, int64_t frames) {
  auto w = torch::zeros({frames}, torch::kFloat32);
  w.narrow(0, f.begin, f.end - f.begin).fill_(1);
  const int64_t before = f.begin - f.region_begin, after = f.region_end - f.end;
  w.narrow(0, f.region_begin, before).copy_(torch::arange(1, before + 1, torch::kFloat32) / (before + 1));
  w.narrow(0, f.end, after).copy_(torch::arange(after, 0, -1, torch::kFloat32) / (after + 1));
  return w;
}

// Window starts over the region, each window sharing `overlap` frames with the one before and
// the first starting `overlap` frames early where it can, so it sees kept frames to continue.
std::vector<int64_t> region_windows(const Frames& f, int64_t frames, int64_t window, int64_t overlap) {
  std::vector<int64_t> starts;
  int64_t start = std::clamp<int64_t>(f.region_begin - overlap, 0, frames - window);
  while (true) {
    starts.push_back(start);
    if (start + window >= f.region_end) break;
    start = std::min(start + window - overlap, frames - window);
  }
  return starts;
}

// Regenerates the free entries (free (C, T, 151) bool) of normalized motion `kept` (C, T, 151)
// window by window; each window inpaints everything else and the frames earlier windows made,
// then cross-fades those frames as generation does. Returns the new normalized motion.
torch::Tensor sample_free_part(const audio::Audio& song, const std::string& source, Models& models,
                               const GenerateOptions& options, const torch::Tensor& kept, const torch::Tensor& free,
                               const torch::Tensor& requested, const Frames& f) {
  const int64_t window = models.motion.data.window, frames = kept.size(1), real = kept.size(0);
  const MotionConditions conditions = motion_conditions(models, requested, options.device);
  const int64_t dancers = conditions.dancers;
  auto motion = data::pad_dancers(kept.unsqueeze(0), dancers, 1).to(options.device);  // (1, C', T, 151)
  const auto free_padded =
      torch::cat({free, torch::zeros({dancers - real, frames, motion::kFrameDim}, torch::kBool)}).unsqueeze(0).to(options.device);
  diffusion::TrajectoryDiffusion diffusion(models.motion.model, models.motion.data.normalizer, options.precision);
  int64_t generated_until = 0;  // frames before it were regenerated by an earlier window
  for (const int64_t start : region_windows(f, frames, window, options.overlap_frames)) {
    const auto window_free = free_padded.narrow(2, start, window);
    const int64_t remade = std::clamp<int64_t>(generated_until - start, 0, window);
    auto newly_free = window_free.clone();
    newly_free.narrow(2, 0, remade).fill_(false);
    auto current = motion.narrow(2, start, window);
    const auto sample = diffusion.sample(window_music(song, start, models, source).to(options.device),
                                         conditions.trajectory.narrow(2, start, window),
                                         options.ddim(), options.guidance_weight,
                                         diffusion::Inpainting{current, ~newly_free}, conditions.present);
    auto written = current.clone();
    write_window(written, sample, 0, remade);
    current.copy_(torch::where(window_free, written, current));
    generated_until = start + window;
  }
  return motion[0].narrow(0, 0, real).cpu();
}

// Copies `from`'s entries into `to` (C, T, ...) for the given dancers, frames [begin, end) and,
// when given, joints (the dimension after frames).
void copy_region(torch::Tensor& to, const torch::Tensor& from, const std::vector<int64_t>& dancers, int64_t begin,
                 int64_t end, const std::vector<int64_t>& joints = {}) {
  const auto joint_index = torch::tensor(joints, torch::kLong);
  for (const int64_t d : dancers) {
    auto target = to[d].narrow(0, begin, end - begin);
    const auto source = from[d].narrow(0, begin, end - begin);
    if (joints.empty()) {
      target.copy_(source);
    } else {
      target.index_copy_(1, joint_index, source.index_select(1, joint_index));
    }
  }
}

// The dance an edit starts from, (C, T, ...) float64: motion.npz's arrays and the requested paths.
struct Base {
  torch::Tensor poses, trans, joints, contacts, requested;
  int64_t frames() const { return poses.size(1); }
};

Base base_of(const DanceFolder& folder) {
  const auto& m = folder.motion;
  return {m.smpl.poses, m.smpl.trans, m.joints, m.contacts, folder.requested};
}

// `base` lengthened to `frames` by holding its last frame (placeholders for frames to be made).
Base lengthened(const Base& base, int64_t frames) {
  const int64_t extra = frames - base.frames();
  const auto hold = [extra](const torch::Tensor& x) {
    auto last = x.narrow(1, x.size(1) - 1, 1);
    std::vector<int64_t> repeats(static_cast<size_t>(x.dim()), 1);
    repeats[1] = extra;
    return torch::cat({x, last.repeat(repeats)}, 1);
  };
  return {hold(base.poses), hold(base.trans), hold(base.joints), hold(base.contacts), hold(base.requested)};
}

// --extend: the frames after the old end, widened backwards by the margin.
Frames extension_frames(const EditRequest& request, int64_t old_frames, int64_t song_frames) {
  const int64_t margin = margin_frames(request);
  if (request.from || request.to) throw Error("--extend continues after the dance's end: leave --from and --to out");
  const int64_t frames = old_frames + std::lround(request.extend_seconds * kFps);
  if (frames > song_frames)
    throw Error("--song lasts " + seconds_text(static_cast<double>(song_frames) / kFps) + " s: extending the " +
                seconds_text(static_cast<double>(old_frames) / kFps) + "-s dance by " +
                seconds_text(request.extend_seconds) + " s needs a song at least " +
                seconds_text(static_cast<double>(frames) / kFps) + " s long");
  Frames f;
  f.begin = old_frames;
  f.end = frames;
  f.region_begin = std::max<int64_t>(0, old_frames - margin);
  f.region_end = frames;
  return f;
}

// The positions of `paths` (C, T, 2) at `frame` as a keyframe.
control::Keyframe keyframe_at(const torch::Tensor& paths, int64_t frame) {
  control::Keyframe key;
  key.time = static_cast<double>(frame) / kFps;
  const auto a = paths.accessor<double, 3>();
  for (int64_t d = 0; d < paths.size(0); ++d) key.positions.push_back({a[d][frame][0], a[d][frame][1]});
  return key;
}

// Seconds the group needs to walk from one formation to another on the planner's minimum-jerk
// paths, whose top speed is kPeakEaseRate (15/8) times their mean, with a quarter to spare; at
// least one second.
double return_time(const control::Formation& from, const control::Formation& to, double max_speed) {
  double farthest = 0;
  for (size_t d = 0; d < from.size(); ++d) farthest = std::max(farthest, std::hypot(to[d].x - from[d].x, to[d].y - from[d].y));
  return std::max(1.0, 1.25 * control::kPeakEaseRate * farthest / max_speed);
}

// The planner's paths start and end at rest; the kept ones may be moving. Over the margin's
// length inside each end of the span, `planned` (C, T, 2) turns from `kept` into the plan by a
// smootherstep weight (zero slope at both ends), so the roots keep their velocity at the seams.
torch::Tensor eased_into(const torch::Tensor& kept, const torch::Tensor& planned, const Frames& f) {
  const int64_t frames = kept.size(1);
  auto weight = torch::zeros({frames}, torch::kFloat64);
  weight.narrow(0, f.begin, f.end - f.begin).fill_(1);
  const auto ramp = [&](int64_t first, int64_t length, bool rising) {
    if (length <= 0) return;
    auto u = torch::arange(0, length, torch::kFloat64) / static_cast<double>(length);
    if (!rising) u = 1 - (u + 1.0 / static_cast<double>(length));
    weight.narrow(0, first, length).copy_(u * u * u * (u * (6 * u - 15) + 10));
  };
  const int64_t span = f.end - f.begin;
  const int64_t before = std::min(f.begin - f.region_begin, span / 2), after = std::min(f.region_end - f.end, span / 2);
  ramp(f.begin, before, true);
  if (f.end < frames) ramp(f.end - after, after, false);
  const auto w = weight.view({1, frames, 1});
  return kept + w * (planned - kept);
}

// The closest two roots come over the span's frames, metres.
double closest_distance(const torch::Tensor& paths, const Frames& f) {
  const auto span = paths.narrow(1, f.begin, f.end - f.begin);  // (C, S, 2)
  const int64_t dancers = paths.size(0);
  double closest = std::numeric_limits<double>::infinity();
  for (int64_t a = 0; a < dancers; ++a)
    for (int64_t b = a + 1; b < dancers; ++b)
      closest = std::min(closest, (span[a] - span[b]).norm(2, -1).min().item<double>());
  return closest;
}

// --formation: `paths` (C, T, 2) with frames [f.begin, f.end) planned from the kept positions at
// f.begin through the plan's keyframes and swaps and, unless the span ends the dance, back to the
// kept positions at f.end, as late as the plan's top speed allows; eased into the kept paths at
// both ends unless easing would bring two dancers closer than the plan's minimum distance.
torch::Tensor planned_span(const control::FormationPlan& plan, const torch::Tensor& paths, const Frames& f) {
  const int64_t frames = paths.size(1);
  const double begin = static_cast<double>(f.begin) / kFps, end = static_cast<double>(f.end) / kFps;
  std::vector<control::Keyframe> keys = {keyframe_at(paths, f.begin)};
  for (const auto& key : plan.keyframes) {
    if (key.time <= begin || key.time >= end)
      fail_file(plan.source, "a keyframe at " + seconds_text(key.time) + " s is outside the span (" +
                                 seconds_text(begin) + " s to " + seconds_text(end) + " s)");
    keys.push_back(key);
  }
  for (const auto& swap : plan.swaps) {
    if (swap.start < begin || swap.end > end)
      fail_file(plan.source, "a swap from " + seconds_text(swap.start) + " s is outside the span (" +
                                 seconds_text(begin) + " s to " + seconds_text(end) + " s)");
  }
  if (f.end < frames) {
    control::Keyframe back = keyframe_at(paths, f.end);
    const double gap = end - keys.back().time;
    back.transition = std::min(gap, return_time(keys.back().positions, back.positions, plan.options.max_speed));
    keys.push_back(back);
  }
  control::Trajectories planned;
  try {
    planned = control::plan_paths(keys, plan.swaps, static_cast<int>(frames), plan.options);
  } catch (const Error& e) {
    fail_file(plan.source, e.what());
  }
  auto result = paths.clone();
  auto a = result.accessor<double, 3>();
  for (int64_t d = 0; d < result.size(0); ++d) {
    for (int64_t t = f.begin; t < f.end; ++t) {
      const auto& p = planned.at(static_cast<int>(d), static_cast<int>(t));
      a[d][t][0] = p.x;
      a[d][t][1] = p.y;
    }
  }
  const auto eased = eased_into(paths, result, f);
  return closest_distance(eased, f) >= plan.options.min_distance ? eased : result;
}

}  // namespace

audio::Audio music_of_frames(const audio::Audio& song, int64_t first, int64_t count) {
  // Frame k starts at sample k * rate / 30, a whole number at the rates music.wav is written in.
  const double samples_per_frame = song.sample_rate / kFps;
  return audio::slice_samples(song, static_cast<size_t>(std::llround(static_cast<double>(first) * samples_per_frame)),
                              static_cast<size_t>(std::llround(static_cast<double>(count) * samples_per_frame)));
}

BodyParts parse_body_parts(const std::string& name) {
  if (name == "body") return BodyParts::kBody;
  if (name == "upper") return BodyParts::kUpper;
  if (name == "lower") return BodyParts::kLower;
  throw Error("--parts " + quote(name) + ": expected upper, lower or body");
}

std::string body_parts_name(BodyParts parts) {
  return parts == BodyParts::kBody ? "body" : parts == BodyParts::kUpper ? "upper" : "lower";
}

std::vector<int64_t> joints_of(BodyParts parts) {
  const std::vector<int64_t> lower = {0, 1, 2, 4, 5, 7, 8, 10, 11};
  std::vector<int64_t> joints;
  for (int64_t j = 0; j < motion::kSmplJoints; ++j) {
    const bool is_lower = std::find(lower.begin(), lower.end(), j) != lower.end();
    if (parts == BodyParts::kBody || (parts == BodyParts::kLower) == is_lower) joints.push_back(j);
  }
  return joints;
}

DanceFolder read_dance_folder(const std::string& dir) {
  const fs::path root(dir);
  if (!fs::is_directory(root)) fail_file(dir, "not a Troupe output folder (not a folder)");
  DanceFolder folder;
  folder.dir = dir;
  folder.report = read_json_file(root / "report.json", dir);
  if (!folder.report.contains("model") || !folder.report["model"].is_string())
    fail_file((root / "report.json").string(), "has no model id: not a report of troupe generate");
  if (!fs::exists(root / "motion.npz")) fail_file(dir, "not a Troupe output folder: motion.npz is missing");
  folder.motion = exporting::read_group_motion((root / "motion.npz").string());
  const fs::path trajectories = root / "trajectories.json";
  const json paths = read_json_file(trajectories, dir);
  folder.requested = requested_paths(paths, folder.motion.dancers(), folder.motion.frames(), trajectories.string());
  folder.trajectory_source = paths.value("source", "dbn");
  if (!fs::exists(root / "music.wav")) fail_file(dir, "not a Troupe output folder: music.wav is missing");
  folder.song = audio::decode_file((root / "music.wav").string());
  return folder;
}

namespace {

// The dance to edit and the frames to regenerate: the folder's dance and the span asked for, or,
// to extend, the dance lengthened to the longer song and the frames after its old end.
struct Plan {
  Base base;
  Frames frames;
  std::vector<int64_t> dancers;
};

Plan edit_plan(const DanceFolder& folder, const audio::Audio& song, Models& models, const EditRequest& request,
               const control::BeatGrid& grid) {
  const int64_t old_frames = folder.motion.frames();
  const std::vector<int64_t> dancers = dancers_to_edit(request, folder.motion.dancers(), folder.dir);
  const bool every_dancer = static_cast<int64_t>(dancers.size()) == folder.motion.dancers();
  if ((request.plan || request.extend_seconds > 0) && !every_dancer)
    throw Error(std::string(request.plan ? "--formation" : "--extend") + " moves every dancer: leave --dancers out");
  if (request.plan && request.parts == BodyParts::kUpper)
    throw Error("--formation gives new floor paths, which need new steps: --parts lower or body");
  if (request.extend_seconds <= 0) return {base_of(folder), span_frames(request, grid, old_frames), dancers};
  if (request.parts != BodyParts::kBody) throw Error("--extend makes the whole body: leave --parts out");
  const Frames f = extension_frames(request, old_frames, song_frames(song, models.motion.data.window, "--song"));
  Base base = lengthened(base_of(folder), f.end);
  if (!request.plan) {
    const auto paths = continued_trajectories(song, "--song", models, request.sampling, folder.requested, f.end);
    base.requested.narrow(1, old_frames, f.end - old_frames).copy_(paths);
  }
  return {base, f, dancers};
}

}  // namespace

EditResult edit_dance(const DanceFolder& folder, const audio::Audio& song, Models& models, const EditRequest& request,
                      const control::BeatGrid& grid) {
  const std::string made_by = folder.report["model"].get<std::string>();
  if (made_by != models.id)
    fail_file(folder.dir, "was made with model " + quote(made_by) + ", but the model loaded is " + quote(models.id) +
                              ": pass --model with that model's folder");
  const GenerateOptions& options = request.sampling;
  models.to(options.device);
  Plan plan = edit_plan(folder, song, models, request, grid);
  const Base& old = plan.base;
  const Frames& f = plan.frames;
  const std::vector<int64_t>& dancers = plan.dancers;
  const int64_t frames = old.frames();
  const torch::Tensor requested = request.plan ? planned_span(*request.plan, old.requested, f) : old.requested;

  // The dance as the denoiser sees it, with the contacts motion.npz holds.
  auto metric = motion::encode_motion({old.poses, old.trans});
  metric.narrow(-1, motion::kContactsBegin, 4).copy_(old.contacts);
  // Unclipped both ways: a kept pose outside the training range (a planted foot) must come back as it was.
  const auto kept = models.motion.data.normalizer.normalize_unclipped(metric).to(torch::kFloat32);
  auto free = torch::zeros_like(kept, torch::kBool);
  const auto channels = part_channels(request.parts);
  for (const int64_t d : dancers) free[d].narrow(0, f.region_begin, f.region_end - f.region_begin).copy_(channels.expand({f.region_end - f.region_begin, -1}));

  torch::manual_seed(options.seed);
  const std::string source = request.extend_seconds > 0 ? "--song" : folder.dir + "/music.wav";
  const auto sampled = sample_free_part(song, source, models, options, kept, free, requested, f);
  const auto decoded = motion::decode_motion(
      models.motion.data.normalizer.unnormalize_unclipped(torch::where(free, sampled, kept).to(torch::kFloat64)));

  // The new motion on the new paths, feet planted as generation plants them.
  const std::vector<int64_t> joints = joints_of(request.parts);
  const bool legs_change = request.parts != BodyParts::kUpper;
  const bool new_paths = request.plan || request.extend_seconds > 0;  // only inside the span
  auto poses = old.poses.clone(), trans = old.trans.clone(), contacts = old.contacts.clone();
  if (new_paths) trans.narrow(-1, 0, 2).narrow(1, f.begin, f.end - f.begin).copy_(requested.narrow(1, f.begin, f.end - f.begin));
  const int64_t r0 = f.region_begin, r1 = f.region_end;
  copy_region(poses, decoded.motion.poses, dancers, r0, r1, joints);
  if (legs_change) {
    auto height = trans.narrow(-1, 2, 1);
    copy_region(height, decoded.motion.trans.narrow(-1, 2, 1), dancers, r0, r1);
    copy_region(contacts, (decoded.contacts > 0.5).to(torch::kFloat64), dancers, r0, r1);
    if (options.foot_lock) copy_region(poses, motion::lock_feet(poses, trans, contacts), dancers, r0, r1, joints);
  }

  // Over the margins the old motion turns into the new (rotations by slerp): the frames beside
  // the kept ones are almost the kept ones, planted feet included. What is kept comes from
  // motion.npz itself, bit for bit. New paths differ only inside the span, never in the margins.
  const auto w = blend_weights(f, frames).to(torch::kFloat64).view({1, frames, 1});
  const auto blended_poses = motion::quaternion_to_axis_angle(
      motion::quaternion_slerp(motion::axis_angle_to_quaternion(old.poses), motion::axis_angle_to_quaternion(poses), w));
  Dance dance;
  dance.requested = requested;
  dance.trajectory_source = request.plan ? "plan" : folder.trajectory_source;
  dance.feet_locked = folder.report.value("foot_lock", false);
  dance.poses = old.poses.clone();
  dance.trans = old.trans.clone();
  dance.contacts = old.contacts.clone();
  copy_region(dance.poses, blended_poses, dancers, r0, r1, joints);
  if (new_paths) dance.trans.narrow(-1, 0, 2).copy_(trans.narrow(-1, 0, 2));
  if (legs_change) {
    auto height = dance.trans.narrow(-1, 2, 1);
    const auto old_height = old.trans.narrow(-1, 2, 1);
    copy_region(height, old_height + w * (trans.narrow(-1, 2, 1) - old_height), dancers, r0, r1);
    copy_region(dance.contacts, torch::where(w >= 0.5, contacts, old.contacts), dancers, r0, r1);
  }
  const auto fk = motion::forward_kinematics_axis_angle(motion::smpl_skeleton(), dance.poses, dance.trans);
  dance.joints = old.joints.clone();
  copy_region(dance.joints, fk, dancers, r0, r1);

  EditResult result{std::move(dance), {}};
  result.record = {{"source", folder.dir},
                   {"model", models.id},
                   {"seed", options.seed},
                   {"dancers", dancers},
                   {"parts", body_parts_name(request.parts)},
                   {"from_s", static_cast<double>(f.begin) / kFps},
                   {"to_s", static_cast<double>(f.end) / kFps},
                   {"margin_s", request.margin_seconds},
                   {"regenerated_frames", {r0, r1}}};
  if (request.plan) result.record["formation"] = request.plan->source;
  if (request.extend_seconds > 0) result.record["extended_s"] = static_cast<double>(f.end - f.begin) / kFps;
  return result;
}

Trimmed trim_dance(const DanceFolder& folder, const std::optional<std::string>& from,
                   const std::optional<std::string>& to, const control::BeatGrid& grid, int64_t min_frames) {
  EditRequest span;
  span.from = from;
  span.to = to;
  const Frames f = span_frames(span, grid, folder.motion.frames());
  if (f.end - f.begin < min_frames)
    throw Error("the trimmed dance would last " + seconds_text(static_cast<double>(f.end - f.begin) / kFps) +
                " s, shorter than one " + seconds_text(static_cast<double>(min_frames) / kFps) +
                "-s window of the model");
  const auto cut = [&f](const torch::Tensor& x) { return x.narrow(1, f.begin, f.end - f.begin).clone(); };
  const Base base = base_of(folder);
  Trimmed trimmed;
  trimmed.dance.poses = cut(base.poses);
  trimmed.dance.trans = cut(base.trans);
  trimmed.dance.joints = cut(base.joints);
  trimmed.dance.contacts = cut(base.contacts);
  trimmed.dance.requested = cut(base.requested);
  trimmed.dance.trajectory_source = folder.trajectory_source;
  trimmed.dance.feet_locked = folder.report.value("foot_lock", false);
  trimmed.song = music_of_frames(folder.song, f.begin, f.end - f.begin);
  trimmed.record = {{"source", folder.dir},
                    {"trimmed", true},
                    {"from_s", static_cast<double>(f.begin) / kFps},
                    {"to_s", static_cast<double>(f.end) / kFps}};
  return trimmed;
}

}  // namespace troupe::generate
