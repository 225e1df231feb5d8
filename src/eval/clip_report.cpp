#include "eval/clip_report.h"

#include <functional>
#include <map>

#include "core/error.h"

namespace troupe::eval {
using nlohmann::json;

namespace {

constexpr int64_t kMinimumWindows = 2;  // a Fréchet distance and a diversity need two samples

int64_t windows_in(const std::vector<GroupClip>& clips, const Protocol& protocol, bool generated) {
  int64_t windows = 0;
  for (const auto& clip : clips) windows += scored_windows(clip.joints.size(1), protocol, generated);
  return windows;
}

void require_windows(const ClipSet& set, const Protocol& protocol, bool generated, int64_t minimum = kMinimumWindows) {
  const int64_t windows = windows_in(set.clips, protocol, generated);
  if (windows < minimum)
    fail_file(set.path, std::to_string(set.clips.size()) + " clip(s) give " + std::to_string(windows) +
                            " scored window(s) under protocol '" + protocol.name + "'; evaluation needs at least " +
                            std::to_string(minimum));
}

std::map<int64_t, std::vector<GroupClip>> by_dancer_count(const std::vector<GroupClip>& clips) {
  std::map<int64_t, std::vector<GroupClip>> groups;
  for (const auto& clip : clips) groups[clip.joints.size(0)].push_back(clip);
  return groups;
}

json set_json(const ClipSet& set) {
  json j = {{"path", set.path}, {"kind", set.kind}, {"clips", set.clips.size()}, {"names", set.names}};
  if (!set.split.empty()) j["split"] = set.split;
  for (const auto& [dancers, clips] : by_dancer_count(set.clips)) j["dancer_counts"][std::to_string(dancers)] = clips.size();
  return j;
}

// An evaluate() report without the protocol, which the whole report states once.
json without_protocol(json report) {
  report.erase("protocol");
  return report;
}

// Scores clips; `dancers` is their common dancer count, or 0 for the `all` row.
using Scorer = std::function<json(const std::vector<GroupClip>& clips, int64_t dancers)>;

// The report's frame: the protocol, the generated set, its `all` row and one row per dancer
// count with at least `minimum_windows` scored windows.
json report_by_dancers(const ClipSet& generated, const Protocol& protocol, int64_t minimum_windows,
                       const Scorer& score) {
  json report = {{"protocol", to_json(protocol)},
                 {"generated", set_json(generated)},
                 {"all", score(generated.clips, 0)},
                 {"by_dancers", json::object()},
                 {"skipped_dancer_counts", json::object()}};
  for (const auto& [dancers, clips] : by_dancer_count(generated.clips)) {
    const std::string key = std::to_string(dancers);
    if (windows_in(clips, protocol, true) < minimum_windows) {
      report["skipped_dancer_counts"][key] =
          "fewer than " + std::to_string(minimum_windows) + " scored windows of generated motion";
      continue;
    }
    report["by_dancers"][key] = score(clips, dancers);
  }
  return report;
}

}  // namespace

json evaluate_clip_sets(const ClipSet& generated, const ClipSet& reference, const Protocol& protocol) {
  require_windows(generated, protocol, true);
  require_windows(reference, protocol, false);
  const auto reference_groups = by_dancer_count(reference.clips);
  const auto score = [&](const std::vector<GroupClip>& clips, int64_t dancers) {
    if (dancers == 0) return without_protocol(evaluate(clips, reference.clips, protocol));
    const auto same = reference_groups.find(dancers);
    const bool same_count =
        same != reference_groups.end() && windows_in(same->second, protocol, false) >= kMinimumWindows;
    json group = without_protocol(evaluate(clips, same_count ? same->second : reference.clips, protocol));
    group["reference_dancers"] = same_count ? "same" : "all";
    return group;
  };
  json report = report_by_dancers(generated, protocol, kMinimumWindows, score);
  report["reference"] = set_json(reference);
  return report;
}

json evaluate_clip_set_alone(const ClipSet& generated, const Protocol& protocol) {
  require_windows(generated, protocol, true, 1);
  return report_by_dancers(generated, protocol, 1, [&](const std::vector<GroupClip>& clips, int64_t) {
    return without_protocol(evaluate_without_reference(clips, protocol));
  });
}

}  // namespace troupe::eval
