#include "eval/clip_report.h"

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

void require_windows(const ClipSet& set, const Protocol& protocol, bool generated) {
  const int64_t windows = windows_in(set.clips, protocol, generated);
  if (windows < kMinimumWindows)
    fail_file(set.path, std::to_string(set.clips.size()) + " clip(s) give " + std::to_string(windows) +
                            " scored window(s) under protocol '" + protocol.name + "'; evaluation needs at least " +
                            std::to_string(kMinimumWindows));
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

// evaluate()'s report without the protocol, which the whole report states once.
json scores(const std::vector<GroupClip>& generated, const std::vector<GroupClip>& reference, const Protocol& protocol) {
  json report = evaluate(generated, reference, protocol);
  report.erase("protocol");
  return report;
}

}  // namespace

json evaluate_clip_sets(const ClipSet& generated, const ClipSet& reference, const Protocol& protocol) {
  require_windows(generated, protocol, true);
  require_windows(reference, protocol, false);
  json report = {{"protocol", to_json(protocol)},
                 {"generated", set_json(generated)},
                 {"reference", set_json(reference)},
                 {"all", scores(generated.clips, reference.clips, protocol)},
                 {"by_dancers", json::object()},
                 {"skipped_dancer_counts", json::object()}};
  const auto reference_groups = by_dancer_count(reference.clips);
  for (const auto& [dancers, clips] : by_dancer_count(generated.clips)) {
    const std::string key = std::to_string(dancers);
    if (windows_in(clips, protocol, true) < kMinimumWindows) {
      report["skipped_dancer_counts"][key] = "fewer than 2 scored windows of generated motion";
      continue;
    }
    const auto same = reference_groups.find(dancers);
    const bool same_count =
        same != reference_groups.end() && windows_in(same->second, protocol, false) >= kMinimumWindows;
    json group = scores(clips, same_count ? same->second : reference.clips, protocol);
    group["reference_dancers"] = same_count ? "same" : "all";
    report["by_dancers"][key] = std::move(group);
  }
  return report;
}

}  // namespace troupe::eval
