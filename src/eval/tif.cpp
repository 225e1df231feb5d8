#include "eval/tif.h"

#include <algorithm>

#include "core/error.h"
#include "eval/vector_ops.h"

namespace troupe::eval {
using torch::indexing::Slice;

const std::vector<BoneCapsule>& smpl_bone_capsules() {
  static const std::vector<BoneCapsule> capsules = {
      {0, 1, 0.10},    {0, 2, 0.10},    {0, 3, 0.11},    {1, 4, 0.07},   {2, 5, 0.07},   {3, 6, 0.11},
      {4, 7, 0.05},    {5, 8, 0.05},    {6, 9, 0.12},    {7, 10, 0.04},  {8, 11, 0.04},  {9, 12, 0.06},
      {9, 13, 0.06},   {9, 14, 0.06},   {12, 15, 0.10},  {13, 16, 0.05}, {14, 17, 0.05}, {16, 18, 0.045},
      {17, 19, 0.045}, {18, 20, 0.035}, {19, 21, 0.035}, {20, 22, 0.03}, {21, 23, 0.03}};
  return capsules;
}

namespace {

// Narrow-phase slots are processed in blocks of this many (pair, frame) slots, which bounds the
// (slots, 23, 23) candidate masks to a few MB.
constexpr int64_t kSlotsPerBlock = 8192;

// Closest distance between segments [p1, q1] and [p2, q2], batched (Ericson, Real-Time Collision
// Detection §5.1.9, the clamped-parameter solution).
torch::Tensor segment_distance(const torch::Tensor& p1, const torch::Tensor& q1, const torch::Tensor& p2,
                               const torch::Tensor& q2) {
  constexpr double tiny = 1e-12;
  const auto d1 = q1 - p1, d2 = q2 - p2, r = p1 - p2;
  const auto a = row_dot(d1, d1).clamp_min(tiny), e = row_dot(d2, d2).clamp_min(tiny);
  const auto b = row_dot(d1, d2), c = row_dot(d1, r), f = row_dot(d2, r);
  const auto denominator = a * e - b * b;
  // Parallel segments (denominator ≈ 0) may take any s; s = 0 is the textbook choice.
  auto s = torch::where(denominator > tiny, ((b * f - c * e) / denominator.clamp_min(tiny)).clamp(0.0, 1.0),
                        torch::zeros_like(denominator));
  auto t = (b * s + f) / e;
  s = torch::where(t < 0, (-c / a).clamp(0.0, 1.0), torch::where(t > 1, ((b - c) / a).clamp(0.0, 1.0), s));
  t = t.clamp(0.0, 1.0);
  const auto closest1 = p1 + d1 * s.unsqueeze(-1), closest2 = p2 + d2 * t.unsqueeze(-1);
  return row_norm(closest1 - closest2);
}

struct CapsuleTable {
  torch::Tensor parents, children;  // (B) int64
  torch::Tensor radii;              // (B)
};

const CapsuleTable& capsule_table() {
  static const CapsuleTable table = [] {
    std::vector<int64_t> parents, children;
    std::vector<double> radii;
    for (const auto& c : smpl_bone_capsules()) {
      parents.push_back(c.parent);
      children.push_back(c.child);
      radii.push_back(c.radius);
    }
    return CapsuleTable{torch::tensor(parents), torch::tensor(children), torch::tensor(radii, torch::kFloat64)};
  }();
  return table;
}

// Every capsule of every dancer and frame: segment ends and bounding boxes, (..., B, 3) each.
struct Capsules {
  torch::Tensor start, end, lo, hi;
};

Capsules capsules_of(const torch::Tensor& joints) {
  const auto& table = capsule_table();
  const auto start = joints.index_select(-2, table.parents), end = joints.index_select(-2, table.children);
  const auto radius = table.radii.unsqueeze(1);
  return {start, end, torch::minimum(start, end) - radius, torch::maximum(start, end) + radius};
}

// Whether axis-aligned boxes overlap, broadcasting over leading dimensions: (..., 3) -> (...).
torch::Tensor boxes_overlap(const torch::Tensor& lo1, const torch::Tensor& hi1, const torch::Tensor& lo2,
                            const torch::Tensor& hi2) {
  return ((lo1 <= hi2) & (lo2 <= hi1)).all(-1);
}

// One slot = (pair, frame). Whether any capsule of the first body overlaps any of the second:
// bones near the other body's box, then bone pairs whose boxes overlap, then the exact test.
torch::Tensor slots_collide(const Capsules& a, const Capsules& b) {
  const auto body_lo = [](const Capsules& c) { return std::get<0>(c.lo.min(1, true)); };  // (K, 1, 3)
  const auto body_hi = [](const Capsules& c) { return std::get<0>(c.hi.max(1, true)); };
  const auto a_near_b = boxes_overlap(a.lo, a.hi, body_lo(b), body_hi(b));  // (K, B)
  const auto b_near_a = boxes_overlap(b.lo, b.hi, body_lo(a), body_hi(a));
  auto candidates = torch::nonzero(a_near_b.unsqueeze(2) & b_near_a.unsqueeze(1));  // (M, 3): slot, bone a, bone b
  const auto pick = [&](const torch::Tensor& x, int64_t bone_column) {
    return x.index({candidates.select(1, 0), candidates.select(1, bone_column)});
  };
  candidates = candidates.index({boxes_overlap(pick(a.lo, 1), pick(a.hi, 1), pick(b.lo, 2), pick(b.hi, 2))});
  const auto& radii = capsule_table().radii;
  const auto reach = radii.index({candidates.select(1, 1)}) + radii.index({candidates.select(1, 2)});
  const auto touching = segment_distance(pick(a.start, 1), pick(a.end, 1), pick(b.start, 2), pick(b.end, 2)) < reach;
  auto collide = torch::zeros({a.start.size(0)}, torch::kBool);
  collide.index_put_({candidates.select(1, 0).index({touching})}, true);
  return collide;
}

Capsules select_slots(const Capsules& c, const torch::Tensor& dancer, const torch::Tensor& frame) {
  return {c.start.index({dancer, frame}), c.end.index({dancer, frame}), c.lo.index({dancer, frame}),
          c.hi.index({dancer, frame})};
}

}  // namespace

torch::Tensor colliding_pairs_per_frame(const torch::Tensor& group) {
  if (group.dim() != 4 || group.size(2) != 24 || group.size(3) != 3) throw Error("TIF: expected a group (C, T, 24, 3)");
  const auto capsules = capsules_of(group.to(torch::kFloat64));  // (C, T, B, 3)
  const int64_t C = group.size(0), T = group.size(1);
  const auto pairs = torch::triu_indices(C, C, 1);
  const auto first = pairs[0], second = pairs[1];
  auto counts = torch::zeros({T}, torch::kInt64);
  if (first.numel() == 0) return counts;
  // Broad phase: (pairs, T) whether the dancers' whole-body boxes overlap.
  const auto body_lo = std::get<0>(capsules.lo.min(2)), body_hi = std::get<0>(capsules.hi.max(2));  // (C, T, 3)
  const auto slots = torch::nonzero(boxes_overlap(body_lo.index_select(0, first), body_hi.index_select(0, first),
                                                  body_lo.index_select(0, second), body_hi.index_select(0, second)));
  for (int64_t begin = 0; begin < slots.size(0); begin += kSlotsPerBlock) {
    const auto block = slots.index({Slice(begin, std::min(begin + kSlotsPerBlock, slots.size(0)))});
    const auto pair = block.select(1, 0), frame = block.select(1, 1);
    const auto collide = slots_collide(select_slots(capsules, first.index_select(0, pair), frame),
                                       select_slots(capsules, second.index_select(0, pair), frame));
    counts.index_add_(0, frame, collide.to(torch::kInt64));
  }
  return counts;
}

TifScores tif_scores(const torch::Tensor& colliding_pairs, int64_t dancers) {
  const auto counts = colliding_pairs.to(torch::kFloat64);
  const double pairs = static_cast<double>(dancers * (dancers - 1) / 2);
  TifScores s;
  s.unordered_pairs_per_frame = counts.mean().item<double>();
  s.ordered_pairs_per_frame = 2.0 * s.unordered_pairs_per_frame;
  s.pair_slot_fraction = pairs > 0 ? s.unordered_pairs_per_frame / pairs : 0.0;
  s.frames_with_collision = (counts > 0).to(torch::kFloat64).mean().item<double>();
  return s;
}

TifScores trajectory_intersection_frequency(const torch::Tensor& group) {
  return tif_scores(colliding_pairs_per_frame(group), group.size(0));
}

}  // namespace troupe::eval
