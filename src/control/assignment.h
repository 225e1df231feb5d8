#pragma once
// Which dancer goes to which slot when a group changes formation: the assignment that minimises the
// total squared travel, solved exactly by the Hungarian method.
#include <vector>

#include "control/formation.h"

namespace troupe::control {

// The slot of `to` each dancer of `from` takes, minimising the total squared travel (exact, by the
// Hungarian method). With that assignment straight simultaneous paths between two formations whose
// spacing is at least sqrt(2) times the minimum distance never come closer than it.
std::vector<int> assign_slots(const Formation& from, const Formation& to);

}  // namespace troupe::control
