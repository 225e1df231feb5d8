#include "generate/output.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>

#include "audio/wav_write.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "export/export.h"
#include "export/motion_file.h"
#include "motion/skeleton.h"
#include "viewer/viewer_page.h"

namespace troupe::generate {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr const char* kMarker = "report.json";  // every Troupe output has one

exporting::GroupMotion group_motion(const Dance& dance) {
  exporting::GroupMotion motion;
  motion.smpl = {dance.poses.to(torch::kFloat64), dance.trans.to(torch::kFloat64)};
  motion.joints = dance.joints.to(torch::kFloat64);
  motion.contacts = dance.contacts.to(torch::kFloat64);
  motion.fps = kFps;
  return motion;
}

json path_json(const torch::Tensor& xy) {  // (T, 2)
  const auto flat = xy.to(torch::kFloat64).contiguous();
  json frames = json::array();
  for (int64_t t = 0; t < flat.size(0); ++t) frames.push_back({flat[t][0].item<double>(), flat[t][1].item<double>()});
  return frames;
}

json trajectories_json(const Dance& dance) {
  json dancers = json::array();
  for (int64_t d = 0; d < dance.poses.size(0); ++d) {
    dancers.push_back({{"dancer", d},
                       {"requested_xy", path_json(dance.requested[d])},
                       {"root_xy", path_json(dance.trans[d].narrow(-1, 0, 2))}});
  }
  return {{"fps", kFps}, {"up", "z"}, {"units", "m"}, {"source", dance.trajectory_source}, {"dancers", dancers}};
}

viewer::ViewerScene viewer_scene(const Dance& dance, double min_distance, const json& report) {
  viewer::ViewerScene scene;
  scene.dancers = static_cast<int>(dance.poses.size(0));
  scene.frames = static_cast<int>(dance.frames());
  scene.fps = kFps;
  scene.parents = motion::smpl_skeleton().parents;
  const auto joints = dance.joints.to(torch::kFloat32).contiguous();
  scene.joints.assign(joints.data_ptr<float>(), joints.data_ptr<float>() + joints.numel());
  const auto contacts = dance.contacts.to(torch::kUInt8).contiguous();
  scene.contacts.assign(contacts.data_ptr<uint8_t>(), contacts.data_ptr<uint8_t>() + contacts.numel());
  scene.audio_file = "music.wav";
  scene.min_distance = min_distance;
  scene.edits = edited_spans(report, scene.dancers, scene.frames);
  return scene;
}

void write_json(const fs::path& path, const json& j) {
  write_file_atomically(path.string(), [&](std::ostream& out) { out << j.dump(1) << "\n"; });
}

// What `troupe export --to all` writes. The Blender files come last and apart: a Blender that fails
// costs a warning, not the dance.
void write_exports(const exporting::GroupMotion& motion, const fs::path& dir, const fs::path& music,
                   bool with_blender) {
  exporting::ExportOptions exports;
  exports.name = "dance";
  exports.audio_path = music.string();
  std::vector<exporting::Format> blender_formats;
  for (const exporting::Format format : exporting::formats_named("all"))
    (exporting::needs_blender(format) ? blender_formats : exports.formats).push_back(format);
  exporting::export_motion(motion, dir.string(), exports);
  if (!with_blender || blender_formats.empty()) return;
  exports.formats = blender_formats;
  try {
    exporting::export_motion(motion, dir.string(), exports);
  } catch (const Error& e) {
    spdlog::warn("{} (the dance is written without the .blend and .fbx)", e.what());
  }
}

void check_destination(const std::string& dir) {
  if (!fs::exists(dir)) return;
  if (!fs::is_directory(dir)) fail_file(dir, "exists and is not a directory");
  if (!fs::is_empty(dir) && !fs::exists(fs::path(dir) / kMarker)) {
    fail_file(dir, "exists and is not an earlier Troupe output; refusing to replace it");
  }
}

}  // namespace

void write_output(const std::string& dir, const Dance& dance, const audio::Audio& song, const json& report,
                  double min_distance, bool with_blender) {
  check_destination(dir);
  const fs::path building = dir + ".partial";
  try {
    fs::remove_all(building);
    fs::create_directories(building);
    const exporting::GroupMotion motion = group_motion(dance);
    exporting::write_group_motion((building / "motion.npz").string(), motion);
    audio::write_wav_pcm16((building / "music.wav").string(), song.samples, song.sample_rate);
    write_json(building / "trajectories.json", trajectories_json(dance));
    viewer::write_viewer((building / "viewer.html").string(), viewer_scene(dance, min_distance, report));
    write_exports(motion, building / "exports", building / "music.wav", with_blender);
    write_json(building / kMarker, report);
    fs::remove_all(dir);
    fs::rename(building, dir);
  } catch (const fs::filesystem_error& e) {
    fs::remove_all(building);
    fail_file(dir, std::string("cannot write the output: ") + e.code().message());
  } catch (...) {
    std::error_code ignored;
    fs::remove_all(building, ignored);
    throw;
  }
}

namespace {

using EditedSpan = viewer::ViewerScene::EditedSpan;

// A regenerating edit's span, when its record is well-formed.
std::optional<EditedSpan> regenerated_span(const json& edit) {
  const auto dancers = edit.value("dancers", json());
  const auto frames = edit.value("regenerated_frames", json());
  if (!dancers.is_array() || !frames.is_array() || frames.size() != 2 || !frames[0].is_number_integer() ||
      !frames[1].is_number_integer() ||
      !std::all_of(dancers.begin(), dancers.end(), [](const json& d) { return d.is_number_integer(); }))
    return std::nullopt;
  return EditedSpan{dancers.get<std::vector<int>>(), frames[0].get<int>(), frames[1].get<int>()};
}

// A trim renumbers the frames: the spans before it move back by its start and lose what it cut.
void apply_trim(std::vector<EditedSpan>& spans, const json& trim) {
  const auto from = trim.value("from_s", json()), to = trim.value("to_s", json());
  if (!from.is_number() || !to.is_number()) return;
  const int begin = static_cast<int>(std::lround(from.get<double>() * kFps));
  const int end = static_cast<int>(std::lround(to.get<double>() * kFps));
  std::vector<EditedSpan> kept;
  for (EditedSpan span : spans) {
    span.first_frame = std::max(span.first_frame, begin) - begin;
    span.end_frame = std::min(span.end_frame, end) - begin;
    if (span.first_frame < span.end_frame) kept.push_back(span);
  }
  spans = kept;
}

}  // namespace

std::vector<EditedSpan> edited_spans(const json& report, int dancer_count, int frame_count) {
  std::vector<EditedSpan> spans;
  const auto edits = report.value("edits", json::array());
  if (!edits.is_array()) return spans;
  for (const auto& edit : edits) {
    if (!edit.is_object()) continue;
    if (edit.contains("trimmed") && edit["trimmed"] == true) {
      apply_trim(spans, edit);
    } else if (const auto span = regenerated_span(edit)) {
      spans.push_back(*span);
    }
  }
  const auto fits = [&](const EditedSpan& span) {
    return span.first_frame >= 0 && span.first_frame < span.end_frame && span.end_frame <= frame_count &&
           std::all_of(span.dancers.begin(), span.dancers.end(), [&](int d) { return d >= 0 && d < dancer_count; });
  };
  spans.erase(std::remove_if(spans.begin(), spans.end(), [&](const EditedSpan& s) { return !fits(s); }), spans.end());
  return spans;
}

std::string viewer_path(const std::string& dir) { return (fs::absolute(dir) / "viewer.html").string(); }

}  // namespace troupe::generate
