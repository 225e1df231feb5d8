#include "synth/dancer.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "motion/rotations.h"
#include "motion/up_axis.h"
#include "synth/beat_clock.h"
#include "synth/dancer_body.h"
#include "synth/phrase_plan.h"
#include "synth/small_algebra.h"
#include "synth/style_vocabularies.h"

// The body is modelled in SMPL's native Y-up frame (+x the body's left, +y up, +z forward), where the rest
// offsets live, and converted to Z-up once at the end (motion::yup_to_zup); synth/floor_path.h brings the
// Z-up floor path into that frame.
namespace troupe::synth::choreography {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// ---- Footsteps.
struct Step {
  int foot = kLeft;
  double touchdown = -kInf;  // choreography beats
  double liftoff = -kInf;
  double speed = 0;          // the path's speed around the step, m/s
  double lift = 0;           // m the foot rises on its way to this step
  bool walking = false;      // emitted for a moving path or a turn rather than from a footwork move
  Vec3 offset;               // footwork offset in the body frame
  Vec3 ankle;                // world footprint of the ankle while planted
  double yaw = 0;            // world heading of the planted foot
};

struct FootState {
  Vec3 ankle;
  Mat3 rotation;      // world rotation of the foot (the ankle joint's world rotation)
  Vec3 offset;        // footwork offset, for the pelvis sway
  double swing = -1;  // progress through the swing in [0, 1), or -1 while planted
};

constexpr double kTravelSpeed = 0.2;        // m/s: above it the dancer walks the path instead of footwork
constexpr double kWalkSpeed = 1.0;          // m/s: a typical transition between formations
constexpr double kMaxStepAdvance = 0.5;     // m the path may advance per step before steps go to half beats
constexpr double kMinStanceBeats = 0.25;    // a foot stays down at least this long between steps
constexpr double kNeutralHalfWidth = 0.09;  // m from the midline to each ankle, as in SMPL's rest pose
constexpr double kNeutralForward = -0.03;   // m: the ankles sit a little behind the pelvis
constexpr double kToeOut = 6;               // degrees
constexpr double kSwingLoop = 0.03;         // m: the heel-back-then-forward loop of a short swing
constexpr double kMaxSwingSeconds = 0.4;    // a longer swing would drift too slowly to read as a step
constexpr double kLiftPerSwingFrame = 0.0075;  // m: with the loop, keeps every swing frame above 1 cm of travel
constexpr double kMaxSway = 0.08;           // m from the path
constexpr double kMinPelvisHeight = 0.55;
constexpr int kDropSmoothing = 5;           // frames
constexpr double kMoveBlendBeats = 0.5;

// ---- One dancer.
class Dancer {
 public:
  Dancer(const ChoreographySpec& spec, const FloorPath& path)
      : spec_(spec),
        vocabulary_(vocabulary(spec.style)),
        clock_(spec.beat_times),
        path_(path),
        first_beat_(clock_.beat_at(0) - spec.phrase_offset_beats),
        last_beat_(clock_.beat_at(static_cast<double>(spec.frames - 1) / spec.fps) - spec.phrase_offset_beats),
        plan_(spec, vocabulary_, static_cast<int>(std::floor(last_beat_ / spec.beats_per_bar)) + 1) {
    for (int foot : {kLeft, kRight}) {
      planted_ankle_height_[foot] = kPlantedToeHeight - body().offset[kToe[foot]].y;
      legs_[foot] = leg(foot);
    }
    schedule_steps();
    place_footprints();
  }

  motion::SmplMotion dance() const;

 private:
  double seconds_at(double c) const { return clock_.seconds_at(c + spec_.phrase_offset_beats); }
  double body_yaw_at(double c) const { return path_.yaw_at(seconds_at(c)) + turn_angle(plan_.turns(), c); }

  void emit(std::vector<Step>& steps, double touchdown, int foot, const Vec3& offset, double speed, bool walking) {
    Step s;
    s.foot = foot;
    s.touchdown = touchdown;
    s.offset = offset;
    s.speed = speed;
    s.walking = walking;
    steps.push_back(s);
  }

  // Touch-downs bar by bar: a turn bar steps on every half beat, a bar where the path moves walks it on the
  // style's step interval (half beats when a full interval would make the stride too long), and otherwise
  // the section's footwork move is danced in place.
  void schedule_steps() {
    const int bpb = spec_.beats_per_bar;
    const int first_bar = static_cast<int>(std::floor(first_beat_ / bpb)) - 1;
    const int last_bar = static_cast<int>(std::floor(last_beat_ / bpb)) + 1;
    std::vector<Step> steps;
    for (int bar = first_bar; bar <= last_bar; ++bar) {
      const double start = bar * bpb;
      const double beat_seconds = seconds_at(start + 1) - seconds_at(start);
      const double speed = path_.max_speed(seconds_at(start - 0.5), seconds_at(start + bpb + 0.5));
      const bool turn = plan_.is_turn_bar(bar);
      if (turn || speed > kTravelSpeed) {
        double interval = turn ? 0.5 : vocabulary_.travel_step_beats;
        if (speed * interval * beat_seconds > kMaxStepAdvance) interval = 0.5;
        for (double b = 0; b < bpb - 1e-9; b += interval)
          emit(steps, start + b, steps.empty() ? kRight : 1 - steps.back().foot, {}, speed, true);
        continue;
      }
      const auto& section = plan_.section_of_bar(bar);
      const auto& move = vocabulary_.footwork[static_cast<size_t>(section.footwork)];
      const double move_offset = positive_mod(bar - section.first_bar, move.bars) * bpb;
      for (const auto& key : move.steps)
        if (key.beat >= move_offset && key.beat < move_offset + bpb)
          emit(steps, start + key.beat - move_offset, key.foot, {key.side, 0, key.forward}, speed, false);
    }
    // Lift-offs: a foot leaves the floor only after the other foot has landed and after its own short
    // stance, so one foot is always down; walking steps swing longer the faster the path goes, which keeps
    // the stance (and so the stride the pelvis must cover over a planted foot) short.
    double last_touchdown[2] = {-kInf, -kInf};
    for (auto& s : steps) {
      const double earliest = std::max(last_touchdown[s.foot] + kMinStanceBeats, last_touchdown[1 - s.foot]);
      const double window = s.touchdown - earliest;
      const double beat_seconds = seconds_at(s.touchdown) - seconds_at(s.touchdown - 1);
      const double swing = std::min({s.walking ? 0.9 * window : 0.8 * window,
                                     vocabulary_.swing_beats * (s.walking ? 1 + s.speed : 1),
                                     kMaxSwingSeconds / beat_seconds});
      s.liftoff = s.touchdown - swing;
      s.lift = std::max(vocabulary_.lift, kLiftPerSwingFrame * swing * beat_seconds * spec_.fps);
      last_touchdown[s.foot] = s.touchdown;
    }
    for (int foot : {kLeft, kRight}) {
      steps_[foot].push_back(Step{});  // planted from the start
      steps_[foot].back().foot = foot;
    }
    for (const auto& s : steps) steps_[s.foot].push_back(s);
  }

  // Each footprint is where the foot's neutral spot (plus its footwork offset) will be at the middle of its
  // stance, so the pelvis passes over the foot and the stride grows with the path's speed.
  void place_footprints() {
    for (int foot : {kLeft, kRight}) {
      auto& steps = steps_[foot];
      for (size_t i = 0; i < steps.size(); ++i) {
        const double begin = std::max(steps[i].touchdown, first_beat_);
        const double end = i + 1 < steps.size() ? steps[i + 1].liftoff : steps[i].touchdown + 2;
        const double middle = 0.5 * (begin + std::max(end, begin));
        // The foot points halfway between the body's headings at the stance's ends, which halves the hip
        // twist a turn asks of a planted foot; toes turn out except in a turn.
        const double yaw = 0.5 * (body_yaw_at(begin) + body_yaw_at(std::max(end, begin)));
        const double toe_out = (1 - turn_weight(plan_.turns(), middle)) * kToeOut * kDeg;
        const Vec3 neutral{side_sign(foot) * (kNeutralHalfWidth + vocabulary_.stance_width), 0, kNeutralForward};
        Vec3 ankle = path_.position_at(seconds_at(middle)) + rot_y(body_yaw_at(middle)) * (neutral + steps[i].offset);
        ankle.y = planted_ankle_height_[foot];
        steps[i].ankle = ankle;
        steps[i].yaw = yaw + side_sign(foot) * toe_out;
      }
    }
  }

  FootState foot_at(int foot, double c) const {
    const auto& steps = steps_[foot];
    const auto after = std::upper_bound(steps.begin() + 1, steps.end(), c,
                                        [](double beat, const Step& s) { return beat < s.touchdown; });
    const Step& from = *(after - 1);
    FootState state;
    if (after == steps.end() || c < after->liftoff) {
      state.ankle = from.ankle;
      state.rotation = rot_y(from.yaw);
      state.offset = from.offset;
      return state;
    }
    const Step& to = *after;
    const double s = (c - to.liftoff) / (to.touchdown - to.liftoff);
    const double glide = smoothstep(s);
    // The foot must move at every frame of the swing (contact detection takes a still foot as planted): the
    // lift grows with the swing's length, a short step adds a small heel-back loop so the foot is not
    // still at the top either, and the foot stays flat so the toe moves as the ankle does.
    const Vec3 travel = horizontal(to.ankle - from.ankle);
    const double distance = norm(travel);
    const Vec3 direction = distance > 0.01 ? (1 / distance) * travel : rot_y(from.yaw) * Vec3{0, 0, 1};
    const double loop = kSwingLoop * std::max(0.0, 1 - distance / 0.12);
    state.ankle = lerp(from.ankle, to.ankle, glide) - loop * std::sin(2 * M_PI * s) * direction +
                  Vec3{0, to.lift * std::sin(M_PI * s), 0};
    state.rotation = rot_y(from.yaw + glide * (to.yaw - from.yaw));
    state.offset = lerp(from.offset, to.offset, glide);
    state.swing = s;
    return state;
  }

  // The arm move at beat c, cross-faded from the previous bar's move over the first half beat of a bar.
  UpperKey upper_body_at(double c) const {
    const int bpb = spec_.beats_per_bar;
    const int bar = static_cast<int>(std::floor(c / bpb));
    const auto evaluate = [&](const MoveSlot& slot) {
      return evaluate_move(vocabulary_.arm_moves[static_cast<size_t>(slot.move)], c - slot.start_beat,
                           vocabulary_.hit, bpb);
    };
    const MoveSlot current = plan_.arm_move_of_bar(bar, vocabulary_);
    const MoveSlot previous = plan_.arm_move_of_bar(bar - 1, vocabulary_);
    UpperKey pose = evaluate(current);
    const double into_bar = c - bar * bpb;
    if (into_bar < kMoveBlendBeats && previous != current)
      pose = mix(evaluate(previous), pose, ease(into_bar / kMoveBlendBeats));
    return mix(pose, kTurnTuck, turn_weight(plan_.turns(), c));
  }

  struct FramePlan {
    double c = 0;
    double bounce = 0;  // 1 at the bottom of the knee bounce
    double hip_yaw = 0, hip_tilt = 0;
    Vec3 pelvis;
    Mat3 pelvis_rotation;
    FootState feet[2];
  };

  FramePlan plan_frame(int64_t frame) const;
  std::vector<double> pelvis_drop(const std::vector<FramePlan>& frames) const;
  void pose_upper_body(const FramePlan& f, Mat3* local) const;

  const ChoreographySpec& spec_;
  const StyleVocabulary& vocabulary_;
  BeatClock clock_;
  const FloorPath& path_;
  double first_beat_, last_beat_;  // choreography beats of the first and last frames
  PhrasePlan plan_;
  double planted_ankle_height_[2] = {0, 0};
  Leg legs_[2];
  std::vector<Step> steps_[2];  // per foot, by touch-down; the first is the plant the clip starts with
};

// Everything but the pelvis height's reach limit: feet, pelvis over the path with sway, bounce, hips.
Dancer::FramePlan Dancer::plan_frame(int64_t frame) const {
  const double seconds = static_cast<double>(frame) / spec_.fps;
  FramePlan f;
  f.c = clock_.beat_at(seconds) - spec_.phrase_offset_beats;
  const auto& v = vocabulary_;
  for (int foot : {kLeft, kRight}) f.feet[foot] = foot_at(foot, f.c);
  // The pelvis rides over the footwork offsets and shifts toward the stance foot while the other swings.
  Vec3 sway = 0.35 * (f.feet[kLeft].offset + f.feet[kRight].offset);
  for (int foot : {kLeft, kRight})
    if (f.feet[foot].swing >= 0) sway.x -= side_sign(foot) * v.weight_shift * std::sin(M_PI * f.feet[foot].swing);
  if (norm(sway) > kMaxSway) sway = (kMaxSway / norm(sway)) * sway;
  const double yaw = body_yaw_at(f.c);
  f.pelvis = path_.position_at(seconds) + rot_y(yaw) * sway;
  f.bounce = 0.5 + 0.5 * std::cos(2 * M_PI * v.bounces_per_beat * f.c);
  const double standing = planted_ankle_height_[kLeft] - (legs_[kLeft].hip + legs_[kLeft].hip_to_ankle(0)).y;
  // Walking takes the crouch and bounce half out (over a second's ramp): a deep knee bend on a trailing
  // flat foot would bend the ankle past its range.
  const double walking = std::min(path_.mean_speed(seconds - 0.5, seconds + 0.5) / kWalkSpeed, 1.0);
  f.pelvis.y = standing - 0.015 - (1 - 0.5 * walking) * (v.crouch + v.bounce_depth * f.bounce);
  // Hip sway swings with the steps (a full cycle every two beats) and calms down during a turn.
  const double calm = 1 - turn_weight(plan_.turns(), f.c);
  f.hip_yaw = calm * v.hip_yaw * std::sin(M_PI * f.c);
  f.hip_tilt = calm * v.hip_tilt * std::sin(M_PI * f.c);
  f.pelvis_rotation = rot_y(yaw + f.hip_yaw * kDeg) * rot_z(f.hip_tilt * kDeg) * rot_x(0.5 * v.lean * kDeg);
  return f;
}

// How far each frame's pelvis must come down so both planted legs reach their footprints: the raw need,
// spread with a max filter and then a box blur of the same radius, so the result is smooth and never less
// than the need.
std::vector<double> Dancer::pelvis_drop(const std::vector<FramePlan>& frames) const {
  const auto n = static_cast<int64_t>(frames.size());
  std::vector<double> need(frames.size(), 0.0), spread(frames.size(), 0.0), drop(frames.size(), 0.0);
  for (int64_t t = 0; t < n; ++t) {
    const auto& f = frames[t];
    for (int foot : {kLeft, kRight}) {
      if (f.feet[foot].swing >= 0) continue;
      const Vec3 hip = f.pelvis_rotation * legs_[foot].hip;
      const double reach = 0.998 * legs_[foot].reach();
      const double across = norm(horizontal(f.pelvis + hip - f.feet[foot].ankle));
      const double height = f.feet[foot].ankle.y - hip.y + std::sqrt(std::max(reach * reach - across * across, 0.0));
      need[t] = std::max(need[t], f.pelvis.y - height);
    }
  }
  const auto window = [&](const std::vector<double>& in, int64_t t, bool take_max) {
    double acc = 0;
    for (int64_t k = t - kDropSmoothing; k <= t + kDropSmoothing; ++k) {
      const double x = in[static_cast<size_t>(std::clamp<int64_t>(k, 0, n - 1))];
      acc = take_max ? std::max(acc, x) : acc + x;
    }
    return take_max ? acc : acc / (2 * kDropSmoothing + 1);
  };
  for (int64_t t = 0; t < n; ++t) spread[t] = window(need, t, true);
  for (int64_t t = 0; t < n; ++t) drop[t] = window(spread, t, false);
  return drop;
}

// Spine, neck, head, collars, arms: the local rotations of joints 3, 6, 9 and 12-23.
void Dancer::pose_upper_body(const FramePlan& f, Mat3* local) const {
  const auto& v = vocabulary_;
  const UpperKey pose = upper_body_at(f.c);
  // The spine undoes the hip sway so the chest stays on the move's own twist and side bend.
  const double twist = pose.twist - f.hip_yaw;
  const double side = pose.side - 0.7 * f.hip_tilt;
  const double lean = pose.lean + 0.5 * v.lean * (0.5 + 0.5 * f.bounce);
  for (int joint : {3, 6, 9}) local[joint] = rot_yzx_deg(twist / 3, side / 3, lean / 3);
  const double nod = v.head_nod * f.bounce;
  local[12] = rot_yzx_deg(0, 0, 0.4 * nod);
  local[15] = rot_yzx_deg(-0.4 * pose.twist, -0.3 * side, 0.6 * nod);
  const ArmPose* arms[2] = {&pose.left, &pose.right};
  for (int side_index : {kLeft, kRight}) {
    const ArmPose& arm = *arms[side_index];
    // The collar takes a share of an arm raised above the shoulder, as the shoulder blade does.
    const double shrug = 0.15 * std::max(0.0, arm.elevation - 90);
    Mat3 collar = rot_yzx_deg(0, shrug, 0);
    Mat3 shoulder = rot_yzx_deg(-arm.azimuth, arm.elevation - 90 - shrug, arm.twist);
    Mat3 elbow = rot_y(-arm.elbow * kDeg);
    Mat3 wrist = rot_yzx_deg(0, -8, 0);
    if (side_index == kRight) {
      collar = mirrored(collar);
      shoulder = mirrored(shoulder);
      elbow = mirrored(elbow);
      wrist = mirrored(wrist);
    }
    local[13 + side_index] = collar;
    local[16 + side_index] = shoulder;
    local[18 + side_index] = elbow;
    local[20 + side_index] = wrist;
  }
}

motion::SmplMotion Dancer::dance() const {
  const int64_t n = spec_.frames;
  std::vector<FramePlan> frames;
  frames.reserve(static_cast<size_t>(n));
  for (int64_t t = 0; t < n; ++t) frames.push_back(plan_frame(t));
  const auto drop = pelvis_drop(frames);
  std::vector<double> rotations(static_cast<size_t>(n * motion::kSmplJoints * 9));
  std::vector<double> trans(static_cast<size_t>(n * 3));
  for (int64_t t = 0; t < n; ++t) {
    auto& f = frames[static_cast<size_t>(t)];
    f.pelvis.y = std::max(f.pelvis.y - drop[static_cast<size_t>(t)], kMinPelvisHeight);
    Mat3 local[motion::kSmplJoints];
    local[0] = f.pelvis_rotation;
    for (int foot : {kLeft, kRight}) {
      const FootState& fs = f.feet[foot];
      const auto leg = solve_leg(legs_[foot], f.pelvis_rotation, f.pelvis, fs.ankle, fs.rotation,
                                 horizontal(fs.rotation * Vec3{0, 0, 1}));
      local[kHip[foot]] = leg.hip;
      local[kKnee[foot]] = leg.knee;
      local[kAnkle[foot]] = leg.ankle;
    }
    pose_upper_body(f, local);
    double* out = &rotations[static_cast<size_t>(t * motion::kSmplJoints * 9)];
    for (int j = 0; j < motion::kSmplJoints; ++j)
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) *out++ = local[j].m[r][c];
    trans[static_cast<size_t>(3 * t)] = f.pelvis.x;
    trans[static_cast<size_t>(3 * t + 1)] = f.pelvis.y;
    trans[static_cast<size_t>(3 * t + 2)] = f.pelvis.z;
  }
  motion::SmplMotion yup;
  yup.poses = motion::matrix_to_axis_angle(
      torch::tensor(rotations, torch::kFloat64).reshape({n, motion::kSmplJoints, 3, 3}));
  yup.trans = torch::tensor(trans, torch::kFloat64).reshape({n, 3});
  return motion::yup_to_zup(yup);
}

}  // namespace

motion::SmplMotion dance(const ChoreographySpec& spec, const FloorPath& path) { return Dancer(spec, path).dance(); }

}  // namespace troupe::synth::choreography
