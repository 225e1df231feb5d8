#pragma once
// The movement vocabulary of a dance style: arm moves as keyed poses of both arms and the torso,
// footwork moves as touch-downs, and the numbers that set a style's bounce, sway and sharpness; and
// how a looping arm move is played at any beat.
#include <vector>

namespace troupe::synth::choreography {

// An arm pose in degrees: elevation 0 hangs down, 90 is sideways horizontal, 180 overhead; azimuth 0 is out
// to the side, 90 forwards; twist turns the arm about itself (-90 points a bent forearm up from the T-pose);
// elbow is the flexion.
struct ArmPose {
  double elevation, azimuth, twist, elbow;
};
// A key of an arm move at a beat from the move's start: both arms and the torso (degrees: twist to the
// left +, lean forwards +, side bend to the right +).
struct UpperKey {
  double beat;
  ArmPose left, right;
  double twist, lean, side;
};
struct UpperMove {
  int bars;
  std::vector<UpperKey> keys;  // loops: after the last key the move returns to the first
};
// A touch-down at a beat from the move's start; offsets in metres from the foot's neutral spot in the body
// frame (side + = the dancer's left, forward + = the way the dancer faces).
struct StepKey {
  double beat;
  int foot;  // kLeft or kRight (synth/dancer_body.h)
  double side, forward;
};
struct FootworkMove {
  int bars;
  std::vector<StepKey> steps;
};
struct StyleVocabulary {
  std::vector<UpperMove> arm_moves;
  std::vector<FootworkMove> footwork;  // danced in place; a moving path gets walking steps instead
  double travel_step_beats;            // step interval while the path moves
  double swing_beats;                  // how long a foot is in the air, at most
  double lift;                         // swing foot lift, m
  double bounce_depth;                 // pelvis dip on the beat, m
  double bounces_per_beat;
  double crouch;                       // constant knee bend, m of pelvis height
  double stance_width;                 // added to each foot's neutral distance from the midline, m
  double weight_shift;                 // pelvis shift over the stance foot, m
  double hip_yaw, hip_tilt, lean, head_nod;  // degrees
  double hit;                          // fraction of a key interval the arms take to reach the next key
  double turn_chance;                  // chance that a section ends with a 360-degree turn
};

// Elbows in, hands at the chest: the arms during a turn.
constexpr UpperKey kTurnTuck{0, {35, 40, 0, 110}, {35, 40, 0, 110}, 0, 0, 0};

// Linear blends, u = 0 giving a and u = 1 giving b.
ArmPose mix(const ArmPose& a, const ArmPose& b, double u);
UpperKey mix(const UpperKey& a, const UpperKey& b, double u);

// The pose of a looping arm move `phase` beats after its start: the arms travel from key to key with an
// eased start and stop, and reach each key within `hit` of the interval so sharp styles hit their poses.
UpperKey evaluate_move(const UpperMove& move, double phase, double hit, int beats_per_bar);

}  // namespace troupe::synth::choreography
