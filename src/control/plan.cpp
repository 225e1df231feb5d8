#include "control/plan.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <set>

#include "control/assignment.h"
#include "core/error.h"
#include "core/input.h"

namespace troupe::control {
namespace {

using nlohmann::json;

constexpr double kTolerance = 1e-9;

// What a plan may ask for, checked as it is read so that a hostile or mistyped value is refused
// with the plan's name rather than deep in the planner (or, for a negative distance, not at all).
// A keyframe on every beat of a 12-minute song at 200 BPM is 2,400; the caps leave room for that.
constexpr size_t kMaxKeyframes = 5000;
constexpr size_t kMaxSwaps = 5000;
constexpr double kMaxSpeed = 10;  // m/s: faster than any dancer runs
// Plan files are a few kilobytes; this leaves room for thousands of keyframes and no more.
constexpr size_t kMaxPlanBytes = size_t{8} << 20;

std::string seconds(double t) {
  char text[64];
  std::snprintf(text, sizeof text, "%.2f s", t);
  return text;
}

std::string number(double value) {
  char text[64];
  std::snprintf(text, sizeof text, "%g", value);
  return text;
}

// Reads one plan; every message starts with the source and the part of the plan at fault.
class PlanReader {
 public:
  PlanReader(std::string source, int dancers, const BeatGrid& grid)
      : source_(std::move(source)), dancers_(dancers), grid_(grid) {}

  FormationPlan read(const json& root) {
    if (!root.is_object()) fail("plan", "must be a JSON object");
    check_fields(root, {"spacing", "min_distance", "max_speed", "transition", "keyframes", "swaps"}, "plan");
    FormationPlan plan;
    stage_ = plan.options;
    spacing_ = optional_number(root, "spacing", "plan", 1.0);
    check_spacing(spacing_, "plan");
    default_transition_ = root.contains("transition") ? beats_field(root, "transition", "plan") : grid_.beats_per_bar;
    plan.options.min_distance = optional_number(root, "min_distance", "plan", plan.options.min_distance);
    check_range(plan.options.min_distance, 0, 2 * stage_.stage_half_depth, "min_distance", "m", "plan");
    plan.options.max_speed = optional_number(root, "max_speed", "plan", plan.options.max_speed);
    check_range(plan.options.max_speed, 0, kMaxSpeed, "max_speed", "m/s", "plan");
    // Swaps first: they decide who stands where when the keyframes' slots are handed out.
    if (root.contains("swaps")) {
      if (!root["swaps"].is_array()) fail("plan", "\"swaps\" must be an array");
      check_count(root["swaps"].size(), kMaxSwaps, "swaps");
      for (size_t s = 0; s < root["swaps"].size(); ++s) plan.swaps.push_back(read_swap(root["swaps"][s], s));
    }
    if (!root.contains("keyframes") || !root["keyframes"].is_array() || root["keyframes"].empty()) {
      fail("plan", "needs a non-empty \"keyframes\" array");
    }
    check_count(root["keyframes"].size(), kMaxKeyframes, "keyframes");
    for (size_t k = 0; k < root["keyframes"].size(); ++k) {
      plan.keyframes.push_back(read_keyframe(root["keyframes"][k], k, plan));
    }
    return plan;
  }

 private:
  [[noreturn]] void fail(const std::string& where, const std::string& problem) const {
    throw Error(source_ + ": " + where + ": " + problem);
  }

  // Unknown fields are refused so that a misspelt one is not silently ignored.
  void check_fields(const json& object, const std::set<std::string>& allowed, const std::string& where) const {
    for (const auto& item : object.items()) {
      if (!allowed.count(item.key())) fail(where, "unknown field " + quote(item.key()));
    }
  }

  // A distance or speed: more than `low`, at most `high`.
  void check_range(double value, double low, double high, const std::string& key, const std::string& unit,
                   const std::string& where) const {
    if (!(value > low && value <= high))
      fail(where, "\"" + key + "\" is " + number(value) + " " + unit + ", expected more than " + number(low) +
                      " and at most " + number(high));
  }

  // Presets are laid out on the stage, so their spacing is at most its width.
  void check_spacing(double spacing, const std::string& where) const {
    check_range(spacing, 0, 2 * stage_.stage_half_width, "spacing", "m", where);
  }

  void check_count(size_t count, size_t cap, const std::string& key) const {
    if (count > cap)
      fail("plan", "has " + std::to_string(count) + " " + key + ", more than the " + std::to_string(cap) + " allowed");
  }

  // A point of the plan must be on the stage (|x| <= half width, |y| <= half depth).
  void check_on_stage(const Point& p, const std::string& what, const std::string& where) const {
    if (std::abs(p.x) <= stage_.stage_half_width && std::abs(p.y) <= stage_.stage_half_depth) return;
    fail(where, what + " [" + number(p.x) + ", " + number(p.y) + "] is off the stage (|x| <= " +
                    number(stage_.stage_half_width) + " m, |y| <= " + number(stage_.stage_half_depth) + " m)");
  }

  double number_field(const json& object, const std::string& key, const std::string& where) const {
    if (!object.contains(key)) fail(where, "missing \"" + key + "\"");
    if (!object[key].is_number()) fail(where, "\"" + key + "\" must be a number");
    return object[key].get<double>();
  }

  double optional_number(const json& object, const std::string& key, const std::string& where, double fallback) const {
    return object.contains(key) ? number_field(object, key, where) : fallback;
  }

  double beats_field(const json& object, const std::string& key, const std::string& where) const {
    const double beats = number_field(object, key, where);
    if (beats < 0) fail(where, "\"" + key + "\" must not be negative");
    return beats;
  }

  Point point_field(const json& value, const std::string& where) const {
    if (!value.is_array() || value.size() != 2 || !value[0].is_number() || !value[1].is_number()) {
      fail(where, "a position must be [x, y] in metres");
    }
    return {value[0].get<double>(), value[1].get<double>()};
  }

  bool has_beats() const { return grid_.has_beats(); }

  void require_beats(const std::string& where, const std::string& key) const {
    if (!has_beats()) fail(where, "\"" + key + "\" needs the song's beats, and there are fewer than two");
  }

  double time_of_beat(double beat) const { return grid_.time_of_beat(beat); }

  double beat_of_time(double t) const {
    const std::vector<double>& b = grid_.beat_times;
    const size_t after = static_cast<size_t>(std::upper_bound(b.begin(), b.end(), t) - b.begin());
    const size_t at = std::clamp<size_t>(after, 1, b.size() - 1) - 1;
    return static_cast<double>(at) + (t - b[at]) / (b[at + 1] - b[at]);
  }

  // A keyframe's "time" (s), "bar" (its first beat, 0-based) or "beat" (0-based): exactly one.
  double moment(const json& object, const std::string& where) const {
    const int given = static_cast<int>(object.contains("time")) + static_cast<int>(object.contains("bar")) +
                      static_cast<int>(object.contains("beat"));
    if (given != 1) fail(where, "needs exactly one of \"time\", \"bar\" and \"beat\"");
    if (object.contains("time")) return number_field(object, "time", where);
    const std::string key = object.contains("bar") ? "bar" : "beat";
    require_beats(where, key);
    return time_of_beat(number_field(object, key, where) * (key == "bar" ? grid_.beats_per_bar : 1));
  }

  void check_in_song(double t, const std::string& where) const {
    if (t < -kTolerance) fail(where, "is at " + seconds(t) + ", before the song starts");
    if (grid_.duration > 0 && t > grid_.duration + kTolerance) {
      fail(where, "is at " + seconds(t) + ", after the song ends at " + seconds(grid_.duration));
    }
  }

  Keyframe read_keyframe(const json& value, size_t k, const FormationPlan& plan) {
    std::string where = "keyframe " + std::to_string(k);
    if (!value.is_object()) fail(where, "must be a JSON object");
    check_fields(value, {"time", "bar", "beat", "formation", "positions", "spacing", "center", "transition"}, where);
    Keyframe key;
    key.time = moment(value, where);
    where += " (t=" + seconds(key.time) + ")";
    check_in_song(key.time, where);
    if (k > 0) {
      const Keyframe& previous = plan.keyframes[k - 1];
      if (key.time <= previous.time)
        fail(where, "must come after keyframe " + std::to_string(k - 1) + " at " + seconds(previous.time));
      key.transition = transition(value, key.time, previous.time, where);
    }
    apply_swaps_before(key.time, plan.swaps);
    key.positions = positions(value, where);
    standing_ = key.positions;
    return key;
  }

  // Seconds before the keyframe at which the group starts moving; -1 (the whole gap) without beats.
  double transition(const json& value, double time, double previous_time, const std::string& where) const {
    if (value.contains("transition")) {
      require_beats(where, "transition");
      const double start = time_of_beat(beat_of_time(time) - beats_field(value, "transition", where));
      if (start < previous_time - kTolerance) {
        fail(where, "its transition would start at " + seconds(start) + ", before the previous keyframe");
      }
      return time - start;
    }
    if (!has_beats()) return -1;
    return time - std::max(previous_time, time_of_beat(beat_of_time(time) - default_transition_));
  }

  Formation positions(const json& value, const std::string& where) const {
    if (value.contains("formation") == value.contains("positions")) {
      fail(where, "needs exactly one of \"formation\" (a preset name) and \"positions\"");
    }
    if (value.contains("positions")) {
      if (value.contains("spacing") || value.contains("center"))
        fail(where, "\"spacing\" and \"center\" apply to presets only");
      const json& list = value["positions"];
      if (!list.is_array()) fail(where, "\"positions\" must be an array of [x, y]");
      if (static_cast<int>(list.size()) != dancers_) {
        fail(where, "has " + std::to_string(list.size()) + " positions for " + std::to_string(dancers_) + " dancers");
      }
      Formation given;
      for (size_t d = 0; d < list.size(); ++d) {
        given.push_back(point_field(list[d], where));
        check_on_stage(given.back(), "dancer " + std::to_string(d), where);
      }
      return given;
    }
    if (!value["formation"].is_string()) fail(where, "\"formation\" must be a preset name");
    const double spacing = optional_number(value, "spacing", where, spacing_);
    check_spacing(spacing, where);
    Formation preset;
    try {
      preset = preset_formation(value["formation"].get<std::string>(), dancers_, spacing);
    } catch (const Error& e) {
      fail(where, e.what());
    }
    const Point centre = value.contains("center") ? point_field(value["center"], where) : Point{};
    check_on_stage(centre, "the center", where);
    for (Point& p : preset) p = {p.x + centre.x, p.y + centre.y};
    if (standing_.empty()) return preset;
    // Whoever is closest takes each slot, so nobody crosses the floor needlessly.
    const std::vector<int> slots = assign_slots(standing_, preset);
    Formation assigned(preset.size());
    for (size_t d = 0; d < slots.size(); ++d) assigned[d] = preset[slots[d]];
    return assigned;
  }

  // Swaps before a keyframe change who stands where, and so who is nearest to each of its slots.
  // The group holds the first keyframe from the start, so no swap may come before it (the
  // planner's rule, checked here while the swap can still be named).
  void apply_swaps_before(double time, const std::vector<SwapEvent>& swaps) {
    std::vector<SwapEvent> due;
    for (size_t s = 0; s < swaps.size(); ++s) {
      const SwapEvent& e = swaps[s];
      if (e.start < applied_until_ || e.start >= time) continue;
      if (standing_.empty())
        fail("swap " + std::to_string(s) + " (t=" + seconds(e.start) + ")",
             "starts before the first keyframe (t=" + seconds(time) + "), which the group holds from the start");
      due.push_back(e);
    }
    std::sort(due.begin(), due.end(), [](const SwapEvent& l, const SwapEvent& r) { return l.start < r.start; });
    for (const SwapEvent& e : due) std::swap(standing_[e.a], standing_[e.b]);
    applied_until_ = time;
  }

  SwapEvent read_swap(const json& value, size_t s) const {
    const std::string where = "swap " + std::to_string(s);
    if (!value.is_object()) fail(where, "must be a JSON object");
    check_fields(value, {"dancers", "bar", "beat", "beats", "start", "end"}, where);
    const json& pair = value.contains("dancers") ? value["dancers"] : json();
    if (!pair.is_array() || pair.size() != 2 || !pair[0].is_number_integer() || !pair[1].is_number_integer()) {
      fail(where, "needs \"dancers\": [a, b], two dancer indices");
    }
    for (const json& index : pair) {
      // Compared at full width, so that 4294967296 is refused rather than wrapped to dancer 0.
      const bool in_range = index.is_number_unsigned() ? index.get<uint64_t>() < static_cast<uint64_t>(dancers_)
                                                       : index.get<int64_t>() >= 0 && index.get<int64_t>() < dancers_;
      if (!in_range)
        fail(where, "dancer " + index.dump() + " is out of range (" + std::to_string(dancers_) + " dancers)");
    }
    SwapEvent e;
    e.a = pair[0].get<int>();
    e.b = pair[1].get<int>();
    if (e.a == e.b) fail(where, "a dancer cannot swap with itself");
    std::tie(e.start, e.end) = swap_window(value, where);
    if (!(e.end > e.start)) fail(where, "must end after it starts");
    check_in_song(e.start, where);
    check_in_song(e.end, where);
    return e;
  }

  // "bar": k lasts that bar; "beat": i lasts "beats" beats (one bar unless given); or "start" and
  // "end" in seconds.
  std::pair<double, double> swap_window(const json& value, const std::string& where) const {
    const int given = static_cast<int>(value.contains("bar")) + static_cast<int>(value.contains("beat")) +
                      static_cast<int>(value.contains("start") || value.contains("end"));
    if (given != 1) fail(where, "needs exactly one of \"bar\", \"beat\" or \"start\" and \"end\"");
    if (value.contains("beats") && !value.contains("beat")) fail(where, "\"beats\" goes with \"beat\"");
    if (value.contains("start") || value.contains("end")) {
      return {number_field(value, "start", where), number_field(value, "end", where)};
    }
    const std::string key = value.contains("bar") ? "bar" : "beat";
    require_beats(where, key);
    const double first = number_field(value, key, where) * (key == "bar" ? grid_.beats_per_bar : 1);
    const double length = value.contains("beats") ? beats_field(value, "beats", where) : grid_.beats_per_bar;
    return {time_of_beat(first), time_of_beat(first + length)};
  }

  std::string source_;
  int dancers_;
  BeatGrid grid_;
  PlannerOptions stage_;  // the stage the plan's points must be on
  double spacing_ = 1.0;
  double default_transition_ = 4;
  Formation standing_;  // where each dancer stands after the keyframes read so far
  double applied_until_ = -1e300;
};

}  // namespace

double BeatGrid::time_of_beat(double beat) const {
  const std::vector<double>& b = beat_times;
  const double i = std::clamp(std::floor(beat), 0.0, static_cast<double>(b.size() - 2));
  const size_t at = static_cast<size_t>(i);
  return b[at] + (beat - i) * (b[at + 1] - b[at]);
}

double BeatGrid::time_of(const std::string& moment, const std::string& what) const {
  const auto number = [&](std::string text) {
    char* end = nullptr;
    const double value = std::strtod(text.c_str(), &end);
    if (text.empty() || *end != '\0' || !std::isfinite(value) || value < 0)
      throw Error(what + " " + quote(moment) + ": expected seconds (12.5 or 12.5s), bar:N or beat:N, N >= 0");
    return value;
  };
  for (const auto& [prefix, beats] : {std::pair<std::string, int>{"bar:", beats_per_bar}, {"beat:", 1}}) {
    if (moment.rfind(prefix, 0) != 0) continue;
    if (!has_beats()) throw Error(what + " " + quote(moment) + ": the song has fewer than two beats to count on");
    return time_of_beat(number(moment.substr(prefix.size())) * beats);
  }
  const bool seconds = !moment.empty() && moment.back() == 's';
  return number(seconds ? moment.substr(0, moment.size() - 1) : moment);
}

FormationPlan parse_plan(const std::string& json_text, const std::string& source_name, int dancers,
                         const BeatGrid& grid) {
  if (dancers < 1) throw Error(source_name + ": a plan needs at least one dancer");
  json root;
  try {
    root = json::parse(json_text);
  } catch (const json::exception& e) {  // syntax, and numbers like 1e999 that overflow a double
    throw Error(source_name + ": not valid JSON: " + clip(e.what()));
  }
  FormationPlan plan = PlanReader(source_name, dancers, grid).read(root);
  plan.source = source_name;
  return plan;
}

std::string read_plan_file(const std::string& path) { return read_text_file(path, kMaxPlanBytes, "a formation plan (JSON)"); }

FormationPlan load_plan(const std::string& path, int dancers, const BeatGrid& grid) {
  return parse_plan(read_plan_file(path), path, dancers, grid);
}

}  // namespace troupe::control
