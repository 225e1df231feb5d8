#include "control/path_planner.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <set>
#include <string>
#include <tuple>

#include "core/error.h"
#include "core/input.h"
#include "control/move.h"

namespace troupe::control {
namespace {

constexpr double kTolerance = 1e-9;
// Collisions are checked at every frame and half-way between frames.
constexpr int kSamplesPerFrame = 2;

std::string number(double value, int decimals = 2) {
  char text[64];
  std::snprintf(text, sizeof text, "%.*f", decimals, value);
  return text;
}

std::string keyframe_name(const std::vector<Keyframe>& keys, size_t k) {
  return "keyframe " + std::to_string(k) + " (t=" + number(keys[k].time) + " s)";
}

std::string swap_name(const std::vector<SwapEvent>& swaps, size_t s) {
  const SwapEvent& e = swaps[s];
  return "swap " + std::to_string(s) + " (dancers " + std::to_string(e.a) + " and " + std::to_string(e.b) + ", " +
         number(e.start) + "-" + number(e.end) + " s)";
}

using Path = std::vector<Point>;  // a dancer's positions at an episode's sample times

// A stretch of time in which some dancers move while the rest stand still: the transition into a
// keyframe, or a group of overlapping swaps.
struct Episode {
  std::vector<double> times;
  Formation standing;  // every dancer's position when the episode starts
};

// Dancers planned together: one dancer easing to a keyframe, or the two dancers of a swap. Each
// option gives one move per dancer; options are ordered from most to least natural.
struct Unit {
  std::vector<int> dancers;
  std::vector<std::vector<Move>> options;
};

std::vector<double> sample_times(double start, double end, double fps) {
  const double rate = fps * kSamplesPerFrame;
  std::vector<double> times{start};
  for (double k = std::ceil(start * rate); k / rate < end; ++k) {
    if (k / rate > start) times.push_back(k / rate);
  }
  times.push_back(end);
  return times;
}

Path sample(const Move& m, const std::vector<double>& times) {
  Path path;
  for (double t : times) path.push_back(position(m, t));
  return path;
}

double closest_approach(const Path& a, const Path& b) {
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < a.size(); ++i) best = std::min(best, distance(a[i], b[i]));
  return best;
}

// Why a single option cannot be used on its own (off the stage, too fast, its dancers too close to
// each other), or nothing.
std::optional<std::string> intrinsic_problem(const Unit& unit, size_t option, const std::vector<Path>& paths,
                                             const Episode& episode, const PlannerOptions& o) {
  for (size_t i = 0; i < paths.size(); ++i) {
    const int dancer = unit.dancers[i];
    for (const Point& p : paths[i]) {
      if (std::abs(p.x) > o.stage_half_width + kTolerance || std::abs(p.y) > o.stage_half_depth + kTolerance) {
        return "dancer " + std::to_string(dancer) + " would leave the stage";
      }
    }
    double fastest = 0;
    for (double t : episode.times) fastest = std::max(fastest, speed(unit.options[option][i], t));
    if (fastest > o.max_speed + kTolerance) {
      return "dancer " + std::to_string(dancer) + " would need " + number(fastest) + " m/s (maximum " +
             number(o.max_speed) + " m/s)";
    }
  }
  for (size_t i = 0; i < paths.size(); ++i) {
    for (size_t j = i + 1; j < paths.size(); ++j) {
      const double gap = closest_approach(paths[i], paths[j]);
      if (gap < o.min_distance - kTolerance) {
        return "dancers " + std::to_string(unit.dancers[i]) + " and " + std::to_string(unit.dancers[j]) +
               " would pass " + number(gap) + " m apart (minimum " + number(o.min_distance) + " m)";
      }
    }
  }
  return std::nullopt;
}

// Prioritized planning: units take, in priority order, their first option that keeps clear of every
// dancer already placed (those standing still first), backtracking when a later unit is left
// without one. When the search fails, the unit that got stuck is moved to the front and the search
// starts over, until an order works or the orders run out.
class EpisodePlanner {
 public:
  EpisodePlanner(Episode episode, std::vector<Unit> units, const PlannerOptions& options)
      : episode_(std::move(episode)), units_(std::move(units)), options_(options) {
    for (const Unit& unit : units_) {
      std::vector<std::vector<Path>> unit_paths;
      std::vector<bool> usable;
      for (size_t k = 0; k < unit.options.size(); ++k) {
        std::vector<Path> paths;
        for (const Move& m : unit.options[k]) paths.push_back(sample(m, episode_.times));
        usable.push_back(!intrinsic_problem(unit, k, paths, episode_, options_));
        unit_paths.push_back(std::move(paths));
      }
      paths_.push_back(std::move(unit_paths));
      usable_.push_back(std::move(usable));
    }
  }

  // The option chosen for each unit, or nothing; failed_unit() then names the unit that got stuck.
  std::optional<std::vector<size_t>> plan() {
    std::vector<size_t> order(units_.size());
    for (size_t u = 0; u < order.size(); ++u) order[u] = u;
    std::set<std::vector<size_t>> tried;
    while (tried.insert(order).second) {
      std::vector<size_t> chosen(units_.size());
      const std::optional<size_t> stuck = plan_in_order(order, chosen);
      if (!stuck) return chosen;
      failed_unit_ = *stuck;
      order.erase(std::find(order.begin(), order.end(), *stuck));
      order.insert(order.begin(), *stuck);
    }
    return std::nullopt;
  }

  size_t failed_unit() const { return failed_unit_; }

  // What goes wrong with a unit's most natural option when everyone else takes theirs.
  std::string describe_problem(size_t unit) const {
    if (auto problem = intrinsic_problem(units_[unit], 0, paths_[unit][0], episode_, options_)) return *problem;
    std::vector<Path> others = standing_paths();
    std::vector<int> other_dancers = standing_dancers();
    for (size_t u = 0; u < units_.size(); ++u) {
      if (u == unit) continue;
      for (size_t i = 0; i < units_[u].dancers.size(); ++i) {
        others.push_back(paths_[u][0][i]);
        other_dancers.push_back(units_[u].dancers[i]);
      }
    }
    double gap = std::numeric_limits<double>::infinity();
    int dancer = -1, other = -1;
    for (size_t i = 0; i < units_[unit].dancers.size(); ++i) {
      for (size_t j = 0; j < others.size(); ++j) {
        const double d = closest_approach(paths_[unit][0][i], others[j]);
        if (d < gap) std::tie(gap, dancer, other) = std::tuple(d, units_[unit].dancers[i], other_dancers[j]);
      }
    }
    return "dancers " + std::to_string(std::min(dancer, other)) + " and " + std::to_string(std::max(dancer, other)) +
           " would pass " + number(gap) + " m apart (minimum " + number(options_.min_distance) + " m)";
  }

 private:
  std::vector<int> standing_dancers() const {
    std::vector<bool> moving(episode_.standing.size(), false);
    for (const Unit& unit : units_) {
      for (int d : unit.dancers) moving[d] = true;
    }
    std::vector<int> dancers;
    for (size_t d = 0; d < moving.size(); ++d) {
      if (!moving[d]) dancers.push_back(static_cast<int>(d));
    }
    return dancers;
  }

  std::vector<Path> standing_paths() const {
    std::vector<Path> paths;
    for (int d : standing_dancers()) paths.emplace_back(episode_.times.size(), episode_.standing[d]);
    return paths;
  }

  // Depth-first over the units in `order`, each trying its options in turn, so that a unit that
  // finds no way through makes the ones before it try their next options. The search gives up after
  // kSearchBudget tries; `stuck` is then the deepest unit that found nothing.
  struct Search {
    size_t budget = kSearchBudget, deepest = 0, stuck = 0;
  };
  static constexpr size_t kSearchBudget = 2000;

  bool search(const std::vector<size_t>& order, size_t depth, std::vector<Path>& placed, std::vector<size_t>& chosen,
              Search& state) const {
    if (depth == order.size()) return true;
    const size_t u = order[depth];
    for (size_t k = 0; k < units_[u].options.size() && state.budget > 0; ++k) {
      --state.budget;
      if (!usable_[u][k] || !keeps_clear(paths_[u][k], placed)) continue;
      chosen[u] = k;
      placed.insert(placed.end(), paths_[u][k].begin(), paths_[u][k].end());
      if (search(order, depth + 1, placed, chosen, state)) return true;
      placed.resize(placed.size() - paths_[u][k].size());
    }
    if (depth >= state.deepest) state = {state.budget, depth, u};
    return false;
  }

  // Fills `chosen`; returns the unit that got stuck when no combination was found.
  std::optional<size_t> plan_in_order(const std::vector<size_t>& order, std::vector<size_t>& chosen) const {
    std::vector<Path> placed = standing_paths();
    Search state;
    if (search(order, 0, placed, chosen, state)) return std::nullopt;
    return state.stuck;
  }

  bool keeps_clear(const std::vector<Path>& paths, const std::vector<Path>& placed) const {
    for (const Path& mine : paths) {
      for (const Path& theirs : placed) {
        if (closest_approach(mine, theirs) < options_.min_distance - kTolerance) return false;
      }
    }
    return true;
  }

  Episode episode_;
  std::vector<Unit> units_;
  PlannerOptions options_;
  std::vector<std::vector<std::vector<Path>>> paths_;  // [unit][option][dancer of the unit]
  std::vector<std::vector<bool>> usable_;              // [unit][option]
  size_t failed_unit_ = 0;
};

// Each dancer's moves in time order; between and around them the dancer stands still.
using Schedule = std::vector<std::vector<Move>>;

Point position_at(const Schedule& schedule, const Formation& initial, int dancer, double t) {
  Point p = initial[dancer];
  for (const Move& m : schedule[dancer]) {
    if (m.start > t) break;
    p = position(m, t);
  }
  return p;
}

// Detours for a dancer easing from `from` to `to` within [start, end]: a sideways bump to either
// side, a late start or an early finish, cheapest first.
std::vector<std::vector<Move>> easing_options(Point from, Point to, double start, double end, double min_distance) {
  struct Timing {
    double late, early;  // fractions of the window left out at the start and at the end
  };
  const Timing timings[] = {{0, 0}, {0.25, 0}, {0, 0.25}, {0.5, 0}, {0, 0.5}};
  const double bumps[] = {0, 0.5, 1, 1.5, 2, 3, 4, 6};
  std::vector<std::pair<double, Move>> ranked;
  const double window = end - start;
  for (const Timing& timing : timings) {
    for (double size : bumps) {
      for (double side : {1.0, -1.0}) {
        if (size == 0 && side < 0) continue;
        Move m;
        m.start = start + timing.late * window;
        m.end = end - timing.early * window;
        m.from = from;
        m.to = to;
        m.bump = side * size * min_distance;
        // A quarter of the window held still costs about as much as a bump of 1.5 minimum distances.
        ranked.push_back({size + 6 * (timing.late + timing.early), m});
      }
    }
  }
  std::stable_sort(ranked.begin(), ranked.end(), [](const auto& l, const auto& r) { return l.first < r.first; });
  std::vector<std::vector<Move>> options;
  for (const auto& entry : ranked) options.push_back({entry.second});
  return options;
}

// Half-ellipses for a swap, both ways round: the full circle first, then flatter ones that stay
// closer to the line between the two (keeping them min_distance apart half-way), then wider ones.
std::vector<std::vector<Move>> swap_options(Point a, Point b, double start, double end, double min_distance) {
  const double apart = distance(a, b);
  std::vector<std::vector<Move>> options;
  for (double flatness : {1.0, 0.75, 0.5, 0.35, 1.5, 2.0}) {
    if (flatness * apart < min_distance) continue;
    for (int turn : {1, -1}) {
      Move there{start, end, a, b, 0, true, flatness, turn};
      Move back{start, end, b, a, 0, true, flatness, turn};
      options.push_back({there, back});
    }
  }
  return options;
}

void check_keyframes(const std::vector<Keyframe>& keys, const PlannerOptions& o) {
  if (keys.empty()) throw Error("formation plan: needs at least one keyframe");
  const size_t dancers = keys[0].positions.size();
  if (dancers == 0) throw Error(keyframe_name(keys, 0) + ": has no dancers");
  for (size_t k = 0; k < keys.size(); ++k) {
    const Keyframe& key = keys[k];
    if (!std::isfinite(key.time)) throw Error("keyframe " + std::to_string(k) + ": time is not a number");
    if (key.positions.size() != dancers) {
      throw Error(keyframe_name(keys, k) + ": has " + std::to_string(key.positions.size()) + " positions for " +
                  std::to_string(dancers) + " dancers");
    }
    if (k > 0 && key.time <= keys[k - 1].time) {
      throw Error(keyframe_name(keys, k) + ": must come after " + keyframe_name(keys, k - 1));
    }
    if (k > 0 && key.transition >= 0 && key.time - key.transition < keys[k - 1].time - kTolerance) {
      throw Error(keyframe_name(keys, k) + ": its " + number(key.transition) + " s transition would start at " +
                  number(key.time - key.transition) + " s, before " + keyframe_name(keys, k - 1) + " is reached");
    }
    for (size_t d = 0; d < dancers; ++d) {
      const Point& p = key.positions[d];
      if (!(std::abs(p.x) <= o.stage_half_width && std::abs(p.y) <= o.stage_half_depth)) {
        throw Error(keyframe_name(keys, k) + ": dancer " + std::to_string(d) + " at (" + number(p.x) + ", " +
                    number(p.y) + ") is off the stage (|x| <= " + number(o.stage_half_width) +
                    " m, |y| <= " + number(o.stage_half_depth) + " m)");
      }
      for (size_t e = 0; e < d; ++e) {
        const double gap = distance(p, key.positions[e]);
        if (gap < o.min_distance - kTolerance) {
          throw Error(keyframe_name(keys, k) + ": dancers " + std::to_string(e) + " and " + std::to_string(d) +
                      " stand " + number(gap) + " m apart (minimum " + number(o.min_distance) + " m)");
        }
      }
    }
  }
}

// The window [start, end] in which the group moves into keyframe k >= 1.
std::pair<double, double> transition_window(const std::vector<Keyframe>& keys, size_t k) {
  const double start = keys[k].transition < 0 ? keys[k - 1].time : keys[k].time - keys[k].transition;
  return {std::max(start, keys[k - 1].time), keys[k].time};
}

void check_swaps(const std::vector<SwapEvent>& swaps, const std::vector<Keyframe>& keys) {
  const int dancers = static_cast<int>(keys[0].positions.size());
  for (size_t s = 0; s < swaps.size(); ++s) {
    const SwapEvent& e = swaps[s];
    if (e.a < 0 || e.a >= dancers || e.b < 0 || e.b >= dancers) {
      throw Error(swap_name(swaps, s) + ": dancer index out of range (" + std::to_string(dancers) + " dancers)");
    }
    if (e.a == e.b) throw Error(swap_name(swaps, s) + ": a dancer cannot swap with itself");
    if (!(e.end > e.start)) throw Error(swap_name(swaps, s) + ": must end after it starts");
    if (e.start < keys[0].time - kTolerance) {
      throw Error(swap_name(swaps, s) + ": starts before the first keyframe, " + keyframe_name(keys, 0));
    }
    for (size_t k = 1; k < keys.size(); ++k) {
      const auto [start, end] = transition_window(keys, k);
      if (e.start < end - kTolerance && e.end > start + kTolerance) {
        throw Error(swap_name(swaps, s) + ": overlaps the transition into " + keyframe_name(keys, k) + ", " +
                    number(start) + "-" + number(end) + " s; swaps must fall while the group holds");
      }
    }
    for (size_t r = 0; r < s; ++r) {
      const SwapEvent& other = swaps[r];
      const bool shared = e.a == other.a || e.a == other.b || e.b == other.a || e.b == other.b;
      if (shared && e.start < other.end - kTolerance && e.end > other.start + kTolerance) {
        throw Error(swap_name(swaps, s) + ": overlaps " + swap_name(swaps, r) + ", which moves the same dancer");
      }
    }
  }
}

class PathPlanner {
 public:
  PathPlanner(const std::vector<Keyframe>& keys, const std::vector<SwapEvent>& swaps, const PlannerOptions& o)
      : keys_(keys), swaps_(swaps), options_(o), schedule_(keys[0].positions.size()) {}

  Trajectories run(int frames) {
    plan_episodes();
    Trajectories out;
    out.dancers = static_cast<int>(schedule_.size());
    out.frames = frames;
    for (int d = 0; d < out.dancers; ++d) {
      for (int t = 0; t < frames; ++t) {
        out.xy.push_back(position_at(schedule_, keys_[0].positions, d, t / options_.fps));
      }
    }
    return out;
  }

 private:
  // Transitions and groups of overlapping swaps, in time order (check_swaps made sure they don't overlap).
  void plan_episodes() {
    std::vector<size_t> by_start(swaps_.size());
    for (size_t s = 0; s < by_start.size(); ++s) by_start[s] = s;
    std::sort(by_start.begin(), by_start.end(), [&](size_t l, size_t r) { return swaps_[l].start < swaps_[r].start; });
    size_t next_swap = 0;
    for (size_t k = 1; k <= keys_.size(); ++k) {
      const double until =
          k < keys_.size() ? transition_window(keys_, k).first : std::numeric_limits<double>::infinity();
      while (next_swap < by_start.size() && swaps_[by_start[next_swap]].start < until) {
        std::vector<size_t> group{by_start[next_swap++]};
        double group_end = swaps_[group[0]].end;
        while (next_swap < by_start.size() && swaps_[by_start[next_swap]].start < group_end - kTolerance) {
          group.push_back(by_start[next_swap++]);
          group_end = std::max(group_end, swaps_[group.back()].end);
        }
        plan_swaps(group);
      }
      if (k < keys_.size()) plan_transition(k);
    }
  }

  Formation standing_at(double t) const {
    Formation f;
    for (size_t d = 0; d < schedule_.size(); ++d) f.push_back(position_at(schedule_, keys_[0].positions, d, t));
    return f;
  }

  void commit(const std::vector<Unit>& units, const std::vector<size_t>& chosen) {
    for (size_t u = 0; u < units.size(); ++u) {
      for (size_t i = 0; i < units[u].dancers.size(); ++i) {
        schedule_[units[u].dancers[i]].push_back(units[u].options[chosen[u]][i]);
      }
    }
  }

  void plan_transition(size_t k) {
    const auto [start, end] = transition_window(keys_, k);
    Episode episode{sample_times(start, end, options_.fps), standing_at(start)};
    std::vector<Unit> units;
    for (size_t d = 0; d < schedule_.size(); ++d) {
      const Point from = episode.standing[d], to = keys_[k].positions[d];
      const double travel = distance(from, to);
      if (travel <= kTolerance) continue;
      const double needed =
          end > start ? kPeakEaseRate * travel / (end - start) : std::numeric_limits<double>::infinity();
      if (needed > options_.max_speed + kTolerance) {
        throw Error(keyframe_name(keys_, k) + ": dancer " + std::to_string(d) + " would need " + number(needed) +
                    " m/s to cover " + number(travel) + " m in " + number(end - start) + " s (maximum " +
                    number(options_.max_speed) + " m/s)");
      }
      units.push_back({{static_cast<int>(d)}, easing_options(from, to, start, end, options_.min_distance)});
    }
    // Longest journeys first: they have the least room to detour.
    std::stable_sort(units.begin(), units.end(), [&](const Unit& l, const Unit& r) {
      return distance(l.options[0][0].from, l.options[0][0].to) > distance(r.options[0][0].from, r.options[0][0].to);
    });
    EpisodePlanner planner(episode, units, options_);
    const auto chosen = planner.plan();
    if (!chosen) {
      throw Error(keyframe_name(keys_, k) + ": " + planner.describe_problem(planner.failed_unit()) +
                  ", and no detour within the " + number(end - start) + " s transition avoids it");
    }
    commit(units, *chosen);
  }

  void plan_swaps(const std::vector<size_t>& group) {
    double start = swaps_[group[0]].start, end = start;
    for (size_t s : group) end = std::max(end, swaps_[s].end);
    Episode episode{sample_times(start, end, options_.fps), standing_at(start)};
    std::vector<Unit> units;
    for (size_t s : group) {
      const SwapEvent& e = swaps_[s];
      units.push_back(
          {{e.a, e.b},
           swap_options(episode.standing[e.a], episode.standing[e.b], e.start, e.end, options_.min_distance)});
    }
    EpisodePlanner planner(episode, units, options_);
    const auto chosen = planner.plan();
    if (!chosen) {
      const size_t failed = planner.failed_unit();
      throw Error(swap_name(swaps_, group[failed]) + ": on a half-circle " + planner.describe_problem(failed) +
                  ", and no flatter or wider curve on either side avoids it");
    }
    commit(units, *chosen);
  }

  const std::vector<Keyframe>& keys_;
  const std::vector<SwapEvent>& swaps_;
  PlannerOptions options_;
  Schedule schedule_;
};

}  // namespace

Trajectories plan_paths(const std::vector<Keyframe>& keys, const std::vector<SwapEvent>& swaps, int frames,
                        const PlannerOptions& options) {
  check_fps("path planner", options.fps);
  if (frames < 0) throw Error("path planner: needs frames >= 0");
  check_keyframes(keys, options);
  check_swaps(swaps, keys);
  return PathPlanner(keys, swaps, options).run(frames);
}

}  // namespace troupe::control
