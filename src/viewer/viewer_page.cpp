#include "viewer/viewer_page.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <ostream>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/input.h"
#include "viewer/base64.h"
#include "viewer/palette.h"
#include "viewer/viewer_template.h"

namespace troupe::viewer {

namespace {

constexpr std::string_view kTitleSlot = "__TROUPE_TITLE__";
constexpr std::string_view kSceneSlot = "__TROUPE_SCENE__";
constexpr int kContactsPerFrame = 4;

[[noreturn]] void fail_scene(const std::string& problem) { throw Error("viewer scene: " + problem); }

void validate_skeleton(const ViewerScene& scene) {
  const int joints = static_cast<int>(scene.parents.size());
  if (joints == 0) fail_scene("no skeleton parents");
  for (int j = 0; j < joints; ++j) {
    const int parent = scene.parents[j];
    if (parent >= j || (parent < 0 && parent != -1)) fail_scene("parent of joint " + std::to_string(j) + " is invalid");
  }
  if (scene.contact_joints.size() != kContactsPerFrame) fail_scene("contact_joints must name 4 joints");
  for (int joint : scene.contact_joints)
    if (joint < 0 || joint >= joints) fail_scene("contact joint " + std::to_string(joint) + " is not in the skeleton");
}

std::string escape_html(std::string_view text) {
  std::string out;
  for (char ch : text) {
    switch (ch) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += ch;
    }
  }
  return out;
}

// JSON that is safe inside <script>: "<" only occurs in strings, where \u003c means the same, and
// without it nothing ("</script>", "<!--") can end or bend the script element.
std::string script_safe_json(const nlohmann::json& value) {
  const std::string text = value.dump();
  std::string out;
  out.reserve(text.size());
  for (char ch : text) {
    if (ch == '<') out += "\\u003c"; else out += ch;
  }
  return out;
}

std::string audio_source(const ViewerScene& scene) {
  if (!scene.audio_wav.empty())
    return "data:audio/wav;base64," + base64_encode(scene.audio_wav.data(), scene.audio_wav.size());
  return scene.audio_file;
}

nlohmann::json scene_json(const ViewerScene& scene) {
  nlohmann::json colors = nlohmann::json::array();
  for (int c = 0; c < scene.dancers; ++c) colors.push_back(css_color(dancer_color(c)));
  nlohmann::json json = {
      {"version", 1},
      {"title", scene.title},
      {"dancers", scene.dancers},
      {"frames", scene.frames},
      {"fps", scene.fps},
      {"up", "z"},
      {"units", "m"},
      {"parents", scene.parents},
      {"contact_joints", scene.contact_joints},
      {"colors", colors},
      {"min_distance", scene.min_distance},
      {"audio_src", audio_source(scene)},
      // float32 little-endian, as Float32Array reads it on every platform browsers run on.
      {"joints", base64_encode(scene.joints.data(), scene.joints.size() * sizeof(float))},
  };
  if (!scene.contacts.empty()) json["contacts"] = base64_encode(scene.contacts.data(), scene.contacts.size());
  json["edits"] = nlohmann::json::array();
  for (const auto& edit : scene.edits)
    json["edits"].push_back({{"dancers", edit.dancers}, {"first_frame", edit.first_frame}, {"end_frame", edit.end_frame}});
  return json;
}

// Replaces the one occurrence of `slot` in `page`, starting the search at `from`; returns the
// position after the inserted text.
size_t fill_slot(std::string& page, std::string_view slot, const std::string& text, size_t from) {
  const size_t at = page.find(slot, from);
  if (at == std::string::npos) throw Error("viewer template: " + std::string(slot) + " is missing (broken build?)");
  page.replace(at, slot.size(), text);
  return at + text.size();
}

}  // namespace

void validate(const ViewerScene& scene) {
  if (scene.dancers <= 0 || scene.frames <= 0) fail_scene("needs at least one dancer and one frame");
  check_fps("viewer scene", scene.fps);
  if (!(scene.min_distance >= 0)) fail_scene("min_distance must be non-negative");
  for (const auto& edit : scene.edits) {
    if (edit.first_frame < 0 || edit.end_frame > scene.frames || edit.first_frame >= edit.end_frame)
      fail_scene("an edited span must lie within the frames");
    for (const int d : edit.dancers)
      if (d < 0 || d >= scene.dancers) fail_scene("an edited span names a dancer that is not there");
  }
  validate_skeleton(scene);
  const size_t poses = static_cast<size_t>(scene.dancers) * scene.frames;
  if (scene.joints.size() != poses * scene.parents.size() * 3)
    fail_scene("joints hold " + std::to_string(scene.joints.size()) + " values, the shape needs " +
               std::to_string(poses * scene.parents.size() * 3));
  if (!scene.contacts.empty() && scene.contacts.size() != poses * kContactsPerFrame)
    fail_scene("contacts must be (dancers, frames, 4)");
  for (float v : scene.joints)
    if (!std::isfinite(v)) fail_scene("joints contain NaN or infinity");
  if (!scene.audio_file.empty() && !scene.audio_wav.empty()) fail_scene("give audio_file or audio_wav, not both");
}

std::string viewer_html(const ViewerScene& scene) {
  validate(scene);
  std::string page(viewer_template());
  // The title comes first in the page, so the scene (which may contain any text) is never searched.
  const size_t after_title = fill_slot(page, kTitleSlot, escape_html(scene.title), 0);
  fill_slot(page, kSceneSlot, script_safe_json(scene_json(scene)), after_title);
  return page;
}

void write_viewer(const std::string& path, const ViewerScene& scene) {
  const std::string page = viewer_html(scene);
  write_file_atomically(path, [&](std::ostream& out) {
    out.write(page.data(), static_cast<std::streamsize>(page.size()));
  });
}

}  // namespace troupe::viewer
