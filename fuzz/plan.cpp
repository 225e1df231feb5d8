// The formation-plan parser (control/plan.h) on arbitrary text, against a 40-s song at 120 BPM,
// for one to eight dancers (the first byte). Accepted plans also go through the planner, which
// must refuse with an Error what it cannot plan.
#include <cstdint>
#include <string>

#include "control/plan.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const int dancers = 1 + data[0] % 8;
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  troupe::control::BeatGrid grid;
  for (int b = 0; b < 80; ++b) grid.beat_times.push_back(0.5 * b);
  grid.duration = 40;
  troupe::fuzz::expect_only_troupe_errors([&] {
    const troupe::control::FormationPlan plan = troupe::control::parse_plan(text, "fuzz.json", dancers, grid);
    troupe::control::plan_paths(plan.keyframes, plan.swaps, 40 * 30, plan.options);
  });
  return 0;
}
