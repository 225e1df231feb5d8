#pragma once
// The report of `troupe eval`: evaluate() on every clip (TCDiff Table 1), then once per dancer
// count (Table 2), with the inputs and the protocol written once:
//
//   protocol                 to_json(protocol): every constant
//   generated, reference     path, kind, split, clips, clip names, clips per dancer count
//   all                      counts and metrics over every clip
//   by_dancers               {"<C>": {reference_dancers, counts, metrics}} for each generated count C
//                            with at least 2 scored windows; the reference is restricted to C
//                            dancers when it has 2 windows of them ("same"), else it is all of it ("all")
//   skipped_dancer_counts    {"<C>": why}
#include <nlohmann/json.hpp>

#include "eval/clips.h"
#include "eval/protocol.h"

namespace troupe::eval {

// Throws Error naming a set's path when it gives fewer than 2 scored windows under the protocol.
nlohmann::json evaluate_clip_sets(const ClipSet& generated, const ClipSet& reference, const Protocol& protocol);

// The same report for generated motion without ground truth (evaluate_without_reference): no
// `reference`, and each dancer count's row needs one scored window.
nlohmann::json evaluate_clip_set_alone(const ClipSet& generated, const Protocol& protocol);

}  // namespace troupe::eval
