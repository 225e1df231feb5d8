#include "synth/style_vocabularies.h"

#include "core/error.h"
#include "synth/dancer_body.h"

namespace troupe::synth::choreography {
namespace {

// Arm poses several moves share.
constexpr ArmPose kArmsLow{20, 20, 0, 90};
constexpr ArmPose kHandOnHip{35, -30, 0, 110};
constexpr ArmPose kOverhead{160, 20, 0, 15};
constexpr ArmPose kGoalpost{90, 0, -90, 90};
constexpr ArmPose kForward{90, 90, 0, 10};

StyleVocabulary pop_vocabulary() {
  StyleVocabulary v;
  v.arm_moves = {
      {1, {{0, kOverhead, kArmsLow, 8, 0, -6}, {1, kArmsLow, kOverhead, -8, 0, 6}}},  // arm pump
      {1, {{0, kHandOnHip, {120, 70, 0, 5}, -15, 5, 0}, {2, kHandOnHip, {35, -20, 0, 120}, 0, 0, 0}}},  // point
      {2, {{0, {150, 30, 0, 25}, {120, 30, 0, 25}, 0, 0, 10}, {2, {120, 30, 0, 25}, {150, 30, 0, 25}, 0, 0, -10}}},
      {1, {{0, {30, 40, 0, 90}, {30, -30, 0, 90}, 12, 0, 0}, {1, {30, -30, 0, 90}, {30, 40, 0, 90}, -12, 0, 0}}},
  };
  v.footwork = {
      {1, {{0, kRight, -0.08, 0}, {1, kLeft, -0.12, 0}, {2, kLeft, 0.08, 0}, {3, kRight, 0.12, 0}}},  // step touch
      {1, {{0, kLeft, 0, 0}, {1, kRight, 0, 0}, {2, kLeft, 0, 0}, {3, kRight, 0, 0}}},                // march
      {1, {{0, kRight, 0, 0.08}, {2, kLeft, 0, 0}}},                                                   // hold step
  };
  v.travel_step_beats = 1;
  v.swing_beats = 0.5;
  v.lift = 0.08;
  v.bounce_depth = 0.03;
  v.bounces_per_beat = 1;
  v.crouch = 0.01;
  v.stance_width = 0;
  v.weight_shift = 0.02;
  v.hip_yaw = 0;
  v.hip_tilt = 2;
  v.lean = 0;
  v.head_nod = 6;
  v.hit = 0.5;
  v.turn_chance = 0.4;
  return v;
}

StyleVocabulary hiphop_vocabulary() {
  StyleVocabulary v;
  const ArmPose pump_down{40, 60, 0, 80}, pump_up{25, 20, 0, 60};
  v.arm_moves = {
      {1, {{0, pump_down, pump_down, 0, 10, 0}, {0.5, pump_up, pump_up, 0, 4, 0}, {1, pump_down, pump_down, 0, 10, 0},
           {1.5, pump_up, pump_up, 0, 4, 0}, {2, pump_down, pump_down, 0, 10, 0}, {2.5, pump_up, pump_up, 0, 4, 0},
           {3, pump_down, pump_down, 0, 10, 0}, {3.5, pump_up, pump_up, 0, 4, 0}}},  // bounce arms
      {2, {{0, {130, 20, 0, 30}, {130, 20, 0, 30}, 0, -5, 0}, {2, {30, 60, 0, 100}, {30, 60, 0, 100}, 0, 12, 0},
           {4, {100, -10, 0, 20}, {20, 30, 0, 90}, 15, 5, 0}, {6, {20, 30, 0, 90}, {100, -10, 0, 20}, -15, 5, 0}}},
      {1, {{0, {70, 90, 0, 40}, {70, 90, 0, 40}, 0, 8, 0}, {1, {60, -10, 0, 100}, {60, -10, 0, 100}, 0, -3, 0},
           {2, {75, 80, 0, 60}, {75, 80, 0, 60}, 10, 8, 0}, {3, {60, -10, 0, 100}, {60, -10, 0, 100}, -10, -3, 0}}},
      {1, {{0, kHandOnHip, kHandOnHip, 0, 14, 0}, {0.5, kHandOnHip, kHandOnHip, 0, -4, 0},
           {2, kHandOnHip, kHandOnHip, 0, 14, 0}, {2.5, kHandOnHip, kHandOnHip, 0, -4, 0}}},  // chest pop
  };
  v.footwork = {
      {1, {{0, kRight, 0, 0}, {2, kLeft, 0, 0}}},
      {1, {{0, kLeft, 0, 0}, {1, kRight, 0, 0}, {2, kLeft, 0, 0}, {3, kRight, 0, 0}}},
      {1, {{0, kRight, -0.08, 0}, {1, kLeft, -0.12, 0}, {2, kLeft, 0.08, 0}, {3, kRight, 0.12, 0}}},
  };
  v.travel_step_beats = 1;
  v.swing_beats = 0.55;
  v.lift = 0.10;
  v.bounce_depth = 0.06;
  v.bounces_per_beat = 1;
  v.crouch = 0.04;
  v.stance_width = 0.06;
  v.weight_shift = 0.03;
  v.hip_yaw = 4;
  v.hip_tilt = 2;
  v.lean = 10;
  v.head_nod = 12;
  v.hit = 0.4;
  v.turn_chance = 0.3;
  return v;
}

StyleVocabulary electro_vocabulary() {
  StyleVocabulary v;
  const ArmPose cocked{40, 20, 0, 90}, pulled{40, -30, 0, 120};
  v.arm_moves = {
      {1, {{0, kGoalpost, kGoalpost, 0, 0, 0}, {0.5, {90, 90, 0, 90}, {90, 90, 0, 90}, 0, 0, 0},
           {1, {90, 0, 0, 90}, {90, 0, 0, 90}, 0, 0, 0}, {1.5, kOverhead, cocked, 0, 0, -5},
           {2, kGoalpost, kGoalpost, 0, 0, 0}, {2.5, {90, 90, 0, 90}, {90, 90, 0, 90}, 0, 0, 0},
           {3, cocked, kOverhead, 0, 0, 5}, {3.5, {90, 0, 0, 90}, {90, 0, 0, 90}, 0, 0, 0}}},  // tut
      {1, {{0, {20, 60, 0, 10}, {170, 0, 0, 10}, 0, 0, 0}, {1, {100, 0, 0, 10}, {100, -10, 0, 10}, 0, 0, 0},
           {2, {170, 0, 0, 10}, {20, 60, 0, 10}, 0, 0, 0},
           {3, {100, -10, 0, 10}, {100, 0, 0, 10}, 0, 0, 0}}},  // windmill
      {1, {{0, kForward, pulled, -12, 0, 0}, {0.5, pulled, kForward, 12, 0, 0}, {1, kForward, pulled, -12, 0, 0},
           {1.5, pulled, kForward, 12, 0, 0}, {2, {150, 60, 0, 5}, pulled, -8, 0, 0},
           {2.5, pulled, {150, 60, 0, 5}, 8, 0, 0}, {3, kForward, pulled, -12, 0, 0},
           {3.5, pulled, kForward, 12, 0, 0}}},  // punches
  };
  v.footwork = {
      {1, {{0, kLeft, 0, 0}, {0.5, kRight, 0, 0}, {1, kLeft, 0, 0}, {1.5, kRight, 0, 0}, {2, kLeft, 0, 0},
           {2.5, kRight, 0, 0}, {3, kLeft, 0, 0}, {3.5, kRight, 0, 0}}},  // double time
      {1, {{0, kRight, 0, 0.08}, {0.5, kLeft, 0, 0}, {1, kRight, 0, -0.06}, {1.5, kLeft, 0, 0.08}, {2, kRight, 0, 0},
           {2.5, kLeft, 0, -0.06}, {3, kRight, 0, 0}, {3.5, kLeft, 0, 0}}},  // shuffle
  };
  v.travel_step_beats = 0.5;
  v.swing_beats = 0.3;
  v.lift = 0.06;
  v.bounce_depth = 0.025;
  v.bounces_per_beat = 2;
  v.crouch = 0.02;
  v.stance_width = 0;
  v.weight_shift = 0.015;
  v.hip_yaw = 0;
  v.hip_tilt = 0;
  v.lean = 3;
  v.head_nod = 8;
  v.hit = 0.3;
  v.turn_chance = 0.5;
  return v;
}

StyleVocabulary latin_vocabulary() {
  StyleVocabulary v;
  const ArmPose frame{70, 45, 0, 70}, curved_up{150, 30, 0, 40}, side_low{60, 50, 0, 80};
  v.arm_moves = {
      {2, {{0, frame, frame, 10, 0, -4}, {4, frame, frame, -10, 0, 4}}},                          // frame sway
      {2, {{0, curved_up, side_low, 8, 0, 0}, {4, side_low, curved_up, -8, 0, 0}}},              // one arm up
      {1, {{0, {50, 70, 0, 100}, {40, 20, 0, 60}, 12, 0, 0}, {2, {40, 20, 0, 60}, {50, 70, 0, 100}, -12, 0, 0}}},
  };
  v.footwork = {
      {2, {{0, kLeft, 0, 0.15}, {1, kRight, 0, 0}, {2, kLeft, 0, 0}, {4, kRight, 0, -0.15}, {5, kLeft, 0, 0},
           {6, kRight, 0, 0}}},  // basic: rock forward, rock back
      {2, {{0, kLeft, 0.12, 0}, {1, kRight, 0, 0}, {2, kLeft, 0, 0}, {4, kRight, -0.12, 0}, {5, kLeft, 0, 0},
           {6, kRight, 0, 0}}},  // side basic
  };
  v.travel_step_beats = 1;
  v.swing_beats = 0.45;
  v.lift = 0.05;
  v.bounce_depth = 0.02;
  v.bounces_per_beat = 1;
  v.crouch = 0.02;
  v.stance_width = -0.02;
  v.weight_shift = 0.035;
  v.hip_yaw = 10;
  v.hip_tilt = 6;
  v.lean = 0;
  v.head_nod = 4;
  v.hit = 1.0;
  v.turn_chance = 0.6;
  return v;
}

StyleVocabulary funk_vocabulary() {
  StyleVocabulary v;
  const ArmPose point_up{150, 30, 0, 5}, point_down{30, 70, 0, 10}, wing_up{55, 0, 0, 130}, wing_down{30, 0, 0, 130};
  v.arm_moves = {
      {1, {{0, kHandOnHip, point_up, 0, 0, 8}, {1, kHandOnHip, point_down, 0, 4, -4}}},  // disco point
      {1, {{0, wing_up, wing_up, 0, 8, 0}, {0.5, wing_down, wing_down, 0, 0, 0}, {1, wing_up, wing_up, 0, 8, 0},
           {1.5, wing_down, wing_down, 0, 0, 0}, {2, wing_up, wing_up, 10, 8, 0}, {2.5, wing_down, wing_down, 0, 0, 0},
           {3, wing_up, wing_up, -10, 8, 0}, {3.5, wing_down, wing_down, 0, 0, 0}}},  // funky chicken
      {1, {{0, {60, 70, 0, 120}, {50, 50, 0, 120}, 10, 0, 0}, {0.5, {50, 50, 0, 120}, {60, 70, 0, 120}, 0, 0, 0},
           {1, {60, 70, 0, 120}, {50, 50, 0, 120}, -10, 0, 0}, {1.5, {50, 50, 0, 120}, {60, 70, 0, 120}, 0, 0, 0}}},
  };
  v.footwork = {
      {1, {{0, kRight, 0, 0.12}, {1, kRight, 0, -0.04}, {1.5, kLeft, 0, 0}, {2, kRight, 0, 0}, {3, kLeft, 0, 0}}},
      {1, {{0, kRight, -0.08, 0}, {1, kLeft, -0.12, 0}, {2, kLeft, 0.08, 0}, {3, kRight, 0.12, 0}}},
      {1, {{0, kRight, 0, 0}, {2, kLeft, 0, 0}}},
  };
  v.travel_step_beats = 1;
  v.swing_beats = 0.5;
  v.lift = 0.09;
  v.bounce_depth = 0.05;
  v.bounces_per_beat = 1;
  v.crouch = 0.03;
  v.stance_width = 0.03;
  v.weight_shift = 0.025;
  v.hip_yaw = 5;
  v.hip_tilt = 3;
  v.lean = 5;
  v.head_nod = 10;
  v.hit = 0.5;
  v.turn_chance = 0.35;
  return v;
}

}  // namespace

const StyleVocabulary& vocabulary(Style style) {
  static const StyleVocabulary pop = pop_vocabulary(), hiphop = hiphop_vocabulary(), electro = electro_vocabulary(),
                               latin = latin_vocabulary(), funk = funk_vocabulary();
  switch (style) {
    case Style::kPop: return pop;
    case Style::kHipHop: return hiphop;
    case Style::kElectro: return electro;
    case Style::kLatin: return latin;
    case Style::kFunk: return funk;
  }
  throw Error("choreography: unknown style");
}

}  // namespace troupe::synth::choreography
