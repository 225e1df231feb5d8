#include "synth/choreography.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.h"
#include "motion/rotations.h"
#include "motion/skeleton.h"
#include "motion/up_axis.h"
#include "synth/random.h"

// The body is modelled in SMPL's native Y-up frame (+x the body's left, +y up, +z forward), where the rest
// offsets live, and converted to Z-up once at the end (motion::yup_to_zup). A Z-up floor point (x, y) is
// (x, 0, -y) here and a Z-up yaw about +z is the same angle about +y, so yaw 0 faces +z here and -y there.
namespace troupe::synth {
namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kLeft = 0;
constexpr int kRight = 1;

// ---- Small 3-D algebra. The per-frame work is a few dozen 3x3 products: plain doubles keep it exact and
// cheap; tensors come in only for the output.
struct Vec3 {
  double x = 0, y = 0, z = 0;
};
Vec3 operator+(const Vec3& a, const Vec3& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
Vec3 operator-(const Vec3& a, const Vec3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
Vec3 operator*(double s, const Vec3& a) { return {s * a.x, s * a.y, s * a.z}; }
double dot(const Vec3& a, const Vec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
double norm(const Vec3& a) { return std::sqrt(dot(a, a)); }
Vec3 normalized(const Vec3& a) { return (1.0 / norm(a)) * a; }
Vec3 lerp(const Vec3& a, const Vec3& b, double s) { return a + s * (b - a); }
Vec3 horizontal(const Vec3& a) { return {a.x, 0, a.z}; }

struct Mat3 {
  double m[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
};
Mat3 operator*(const Mat3& a, const Mat3& b) {
  Mat3 r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r.m[i][j] = a.m[i][0] * b.m[0][j] + a.m[i][1] * b.m[1][j] + a.m[i][2] * b.m[2][j];
  return r;
}
Vec3 operator*(const Mat3& a, const Vec3& v) {
  return {a.m[0][0] * v.x + a.m[0][1] * v.y + a.m[0][2] * v.z, a.m[1][0] * v.x + a.m[1][1] * v.y + a.m[1][2] * v.z,
          a.m[2][0] * v.x + a.m[2][1] * v.y + a.m[2][2] * v.z};
}
Mat3 transpose(const Mat3& a) {
  Mat3 r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r.m[i][j] = a.m[j][i];
  return r;
}
Mat3 from_columns(const Vec3& c0, const Vec3& c1, const Vec3& c2) {
  Mat3 r;
  const Vec3 c[3] = {c0, c1, c2};
  for (int j = 0; j < 3; ++j) {
    r.m[0][j] = c[j].x;
    r.m[1][j] = c[j].y;
    r.m[2][j] = c[j].z;
  }
  return r;
}
Mat3 rot_x(double a) {
  const double c = std::cos(a), s = std::sin(a);
  return {{{1, 0, 0}, {0, c, -s}, {0, s, c}}};
}
Mat3 rot_y(double a) {
  const double c = std::cos(a), s = std::sin(a);
  return {{{c, 0, s}, {0, 1, 0}, {-s, 0, c}}};
}
Mat3 rot_z(double a) {
  const double c = std::cos(a), s = std::sin(a);
  return {{{c, -s, 0}, {s, c, 0}, {0, 0, 1}}};
}
// The joint-limit convention of joint_limits.h, R = Ry(y) Rz(z) Rx(x), angles in degrees.
Mat3 rot_yzx_deg(double y, double z, double x) { return rot_y(y * kDeg) * rot_z(z * kDeg) * rot_x(x * kDeg); }
// The mirror image through the body's midplane (x -> -x): a left-side joint rotation becomes the right one.
Mat3 mirrored(Mat3 a) {
  a.m[0][1] = -a.m[0][1];
  a.m[0][2] = -a.m[0][2];
  a.m[1][0] = -a.m[1][0];
  a.m[2][0] = -a.m[2][0];
  return a;
}

double clamp01(double s) { return std::clamp(s, 0.0, 1.0); }
double ease(double s) { return 0.5 - 0.5 * std::cos(M_PI * clamp01(s)); }
double smoothstep(double s) {
  s = clamp01(s);
  return s * s * (3 - 2 * s);
}
double positive_mod(double a, double m) {
  const double r = std::fmod(a, m);
  return r < 0 ? r + m : r;
}
int floor_div(int a, int b) { return static_cast<int>(std::floor(static_cast<double>(a) / b)); }

// ---- The skeleton's rest offsets as Vec3.
struct Body {
  Vec3 offset[motion::kSmplJoints];
};
const Body& body() {
  static const Body b = [] {
    Body r;
    const auto o = motion::smpl_skeleton().offsets.accessor<double, 2>();
    for (int j = 0; j < motion::kSmplJoints; ++j) r.offset[j] = {o[j][0], o[j][1], o[j][2]};
    return r;
  }();
  return b;
}
constexpr int kHip[2] = {1, 2};
constexpr int kKnee[2] = {4, 5};
constexpr int kAnkle[2] = {7, 8};
constexpr int kToe[2] = {10, 11};
// +1 for the left foot (the body's +x), -1 for the right.
double side_sign(int foot) { return foot == kLeft ? 1.0 : -1.0; }

// ---- Movement vocabulary.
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
  int foot;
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

constexpr ArmPose kArmsLow{20, 20, 0, 90};
constexpr ArmPose kHandOnHip{35, -30, 0, 110};
constexpr ArmPose kOverhead{160, 20, 0, 15};
constexpr ArmPose kGoalpost{90, 0, -90, 90};
constexpr ArmPose kForward{90, 90, 0, 10};
// Elbows in, hands at the chest: the arms during a turn.
constexpr UpperKey kTurnTuck{0, {35, 40, 0, 110}, {35, 40, 0, 110}, 0, 0, 0};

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

ArmPose mix(const ArmPose& a, const ArmPose& b, double u) {
  const auto m = [u](double p, double q) { return p + u * (q - p); };
  return {m(a.elevation, b.elevation), m(a.azimuth, b.azimuth), m(a.twist, b.twist), m(a.elbow, b.elbow)};
}
UpperKey mix(const UpperKey& a, const UpperKey& b, double u) {
  const auto m = [u](double p, double q) { return p + u * (q - p); };
  return {0, mix(a.left, b.left, u), mix(a.right, b.right, u), m(a.twist, b.twist), m(a.lean, b.lean),
          m(a.side, b.side)};
}

// The pose of a looping arm move `phase` beats after its start: the arms travel from key to key with an
// eased start and stop, and reach each key within `hit` of the interval so sharp styles hit their poses.
UpperKey evaluate_move(const UpperMove& move, double phase, double hit, int beats_per_bar) {
  const double length = move.bars * beats_per_bar;
  const auto& keys = move.keys;
  phase = positive_mod(phase, length);
  size_t k = keys.size() - 1;
  for (size_t i = 0; i < keys.size(); ++i)
    if (keys[i].beat <= phase) k = i;
  const size_t next = (k + 1) % keys.size();
  const double from = keys[k].beat;
  const double span = positive_mod(keys[next].beat - from, length);
  const double s = span > 0 ? positive_mod(phase - from, length) / span : 0;
  return mix(keys[k], keys[next], ease(s / hit));
}

// ---- Time: beats <-> seconds, linear between the song's beats and extrapolated past the ends.
class BeatClock {
 public:
  explicit BeatClock(const std::vector<double>& times) : t_(times) {}

  double beat_at(double seconds) const {
    const size_t n = t_.size();
    if (seconds <= t_[0]) return (seconds - t_[0]) / (t_[1] - t_[0]);
    if (seconds >= t_[n - 1]) return static_cast<double>(n - 1) + (seconds - t_[n - 1]) / (t_[n - 1] - t_[n - 2]);
    const size_t i = static_cast<size_t>(std::upper_bound(t_.begin(), t_.end(), seconds) - t_.begin()) - 1;
    return static_cast<double>(i) + (seconds - t_[i]) / (t_[i + 1] - t_[i]);
  }
  double seconds_at(double beat) const {
    const size_t n = t_.size();
    if (beat <= 0) return t_[0] + beat * (t_[1] - t_[0]);
    const double last = static_cast<double>(n - 1);
    if (beat >= last) return t_[n - 1] + (beat - last) * (t_[n - 1] - t_[n - 2]);
    const size_t i = static_cast<size_t>(beat);
    return t_[i] + (beat - static_cast<double>(i)) * (t_[i + 1] - t_[i]);
  }

 private:
  std::vector<double> t_;
};

// ---- The planner's floor path, sampled at any time (linear between frames, held past the ends).
struct FloorPath {
  std::vector<Vec3> points;  // Y-up floor points
  std::vector<double> yaw;   // unwrapped, so a turn of the path never jumps by 2 pi
  std::vector<double> speed; // m/s
  double fps = 30;

  double frame_of(double seconds) const {
    return std::clamp(seconds * fps, 0.0, static_cast<double>(points.size() - 1));
  }
  Vec3 position_at(double seconds) const {
    const double u = frame_of(seconds);
    const size_t i = std::min(static_cast<size_t>(u), points.size() - 2);
    return lerp(points[i], points[i + 1], u - static_cast<double>(i));
  }
  double yaw_at(double seconds) const {
    const double u = frame_of(seconds);
    const size_t i = std::min(static_cast<size_t>(u), yaw.size() - 2);
    return yaw[i] + (u - static_cast<double>(i)) * (yaw[i + 1] - yaw[i]);
  }
  double mean_speed(double from_seconds, double to_seconds) const {
    const auto first = static_cast<size_t>(frame_of(from_seconds)), last = static_cast<size_t>(frame_of(to_seconds));
    double sum = 0;
    for (size_t i = first; i <= last; ++i) sum += speed[i];
    return sum / static_cast<double>(last - first + 1);
  }
  double max_speed(double from_seconds, double to_seconds) const {
    double fastest = 0;
    for (auto i = static_cast<size_t>(frame_of(from_seconds)); i <= static_cast<size_t>(frame_of(to_seconds)); ++i)
      fastest = std::max(fastest, speed[i]);
    return fastest;
  }
};

FloorPath read_path(const torch::Tensor& path, const torch::Tensor& facing, double fps) {
  const auto p = path.to(torch::kCPU, torch::kFloat64).contiguous();
  const auto f = facing.to(torch::kCPU, torch::kFloat64).contiguous();
  const auto pa = p.accessor<double, 2>();
  const auto fa = f.accessor<double, 1>();
  FloorPath out;
  out.fps = fps;
  const int64_t n = p.size(0);
  for (int64_t i = 0; i < n; ++i) {
    out.points.push_back({pa[i][0], 0, -pa[i][1]});
    double yaw = fa[i];
    if (i > 0) yaw = out.yaw.back() + std::remainder(yaw - fa[i - 1], 2 * M_PI);
    out.yaw.push_back(yaw);
  }
  for (int64_t i = 0; i < n; ++i) {
    const int64_t a = std::max<int64_t>(i - 1, 0), b = std::min<int64_t>(i + 1, n - 1);
    out.speed.push_back(norm(out.points[b] - out.points[a]) * fps / static_cast<double>(b - a));
  }
  return out;
}

// ---- The phrase plan: per section (by the seed) two arm moves and their order, a footwork move, and
// whether the section's last bar is a turn.
struct Section {
  int first_bar = 0;
  int bars = 8;
  int arm_a = 0, arm_b = 0;
  bool alternate = false;  // A B A B rather than A A B B, in 2-bar slots
  int footwork = 0;
  bool turn = false;
  double turn_direction = 1;
};

struct TurnBar {
  double first_beat, last_beat, direction;
};

// Where an arm move plays: which move and the beat its current run started.
struct MoveSlot {
  int move = 0;
  double start_beat = 0;
  bool operator!=(const MoveSlot& o) const { return move != o.move || start_beat != o.start_beat; }
};

class PhrasePlan {
 public:
  PhrasePlan(const ChoreographySpec& spec, const StyleVocabulary& vocabulary, int last_bar)
      : beats_per_bar_(spec.beats_per_bar) {
    std::vector<int> firsts = spec.section_first_bars;
    if (firsts.empty())
      for (int bar = 0; bar <= std::max(last_bar, 0); bar += 8) firsts.push_back(bar);
    std::sort(firsts.begin(), firsts.end());
    firsts.erase(std::unique(firsts.begin(), firsts.end()), firsts.end());
    for (size_t s = 0; s < firsts.size(); ++s) {
      Rng rng(mix_seed(spec.seed, s));
      Section section;
      section.first_bar = firsts[s];
      section.bars = s + 1 < firsts.size() ? firsts[s + 1] - firsts[s] : 8;
      section.arm_a = static_cast<int>(rng.below(vocabulary.arm_moves.size()));
      section.arm_b = static_cast<int>(rng.below(vocabulary.arm_moves.size()));
      section.alternate = rng.unit() < 0.5;
      section.footwork = static_cast<int>(rng.below(vocabulary.footwork.size()));
      section.turn = section.bars >= 2 && rng.unit() < vocabulary.turn_chance;
      section.turn_direction = rng.unit() < 0.5 ? 1.0 : -1.0;
      sections_.push_back(section);
      if (section.turn) {
        const double first = static_cast<double>((section.first_bar + section.bars - 1) * beats_per_bar_);
        turns_.push_back({first, first + beats_per_bar_, section.turn_direction});
      }
    }
  }

  // Bars before the first section belong to it.
  const Section& section_of_bar(int bar) const {
    size_t s = 0;
    while (s + 1 < sections_.size() && sections_[s + 1].first_bar <= bar) ++s;
    return sections_[s];
  }
  bool is_turn_bar(int bar) const {
    const auto& s = section_of_bar(bar);
    return s.turn && bar == s.first_bar + s.bars - 1;
  }
  const std::vector<TurnBar>& turns() const { return turns_; }

  // Arm moves run in 2-bar slots; a 1-bar move plays twice in its slot.
  MoveSlot arm_move_of_bar(int bar, const StyleVocabulary& vocabulary) const {
    const auto& s = section_of_bar(bar);
    const int slot = floor_div(bar - s.first_bar, 2);
    const bool b_slot = s.alternate ? positive_mod(slot, 2) == 1 : positive_mod(slot, 4) >= 2;
    const int move = b_slot ? s.arm_b : s.arm_a;
    const int move_bars = vocabulary.arm_moves[static_cast<size_t>(move)].bars;
    const int start_bar = move_bars == 2 ? s.first_bar + 2 * slot : bar;
    return {move, static_cast<double>(start_bar * beats_per_bar_)};
  }

 private:
  int beats_per_bar_;
  std::vector<Section> sections_;
  std::vector<TurnBar> turns_;
};

// The extra yaw of the turns up to beat c: each turn bar adds 360 degrees with a trapezoidal rate
// (accelerate over a quarter of the bar, spin, decelerate), so the yaw is continuous and never jumps, and
// little of the turn is left for the feet that land late in the bar and stay down after it.
double turn_angle(const std::vector<TurnBar>& turns, double c) {
  constexpr double a = 0.25;
  const double peak_rate = 1 / (1 - a);
  double angle = 0;
  for (const auto& t : turns) {
    if (c <= t.first_beat) continue;
    const double u = std::min((c - t.first_beat) / (t.last_beat - t.first_beat), 1.0);
    double done;
    if (u < a) done = 0.5 * peak_rate * u * u / a;
    else if (u > 1 - a) done = 1 - 0.5 * peak_rate * (1 - u) * (1 - u) / a;
    else done = peak_rate * (u - a / 2);
    angle += t.direction * 2 * M_PI * done;
  }
  return angle;
}

// 1 in the middle of a turn bar, easing in and out over half a beat at its ends; 0 elsewhere.
double turn_weight(const std::vector<TurnBar>& turns, double c) {
  for (const auto& t : turns)
    if (c >= t.first_beat && c < t.last_beat) return ease(std::min(c - t.first_beat, t.last_beat - c) / 0.5);
  return 0;
}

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
constexpr double kMinKneeFlexion = 3 * kDeg;
constexpr double kMaxKneeFlexion = 140 * kDeg;
constexpr double kMinPelvisHeight = 0.55;
constexpr int kDropSmoothing = 5;           // frames
constexpr double kMoveBlendBeats = 0.5;

// A leg as two bones: the knee is a hinge about the thigh's x axis.
struct Leg {
  Vec3 hip, thigh, shin;  // pelvis->hip, hip->knee, knee->ankle rest offsets
  Vec3 hip_to_ankle(double knee) const { return thigh + rot_x(knee) * shin; }
  // The knee flexion that puts the ankle `distance` from the hip. |thigh + Rx(k) shin|^2 =
  // |thigh|^2 + |shin|^2 + 2 (C + A cos k + B sin k); the length is largest a few degrees short of
  // straight (the rest bones are not collinear) and falls monotonically with flexion beyond it.
  double knee_for_distance(double distance) const {
    const double A = thigh.y * shin.y + thigh.z * shin.z;
    const double B = thigh.z * shin.y - thigh.y * shin.z;
    const double C = thigh.x * shin.x;
    const double K = 0.5 * (distance * distance - dot(thigh, thigh) - dot(shin, shin)) - C;
    const double R = std::hypot(A, B);
    const double knee = std::atan2(B, A) + std::acos(std::clamp(K / R, -1.0, 1.0));
    return std::clamp(knee, kMinKneeFlexion, kMaxKneeFlexion);
  }
  double reach() const { return norm(hip_to_ankle(kMinKneeFlexion)); }
};

Leg leg(int foot) {
  const auto& b = body();
  return {b.offset[kHip[foot]], b.offset[kKnee[foot]], b.offset[kAnkle[foot]]};
}

struct LegRotations {
  Mat3 hip, knee, ankle;  // local
};

// Analytic two-bone IK: the knee flexion comes from the hip-ankle distance, the thigh is turned so the
// hip->ankle line hits the target with the knee pointing along `knee_direction` (the foot's heading), and
// the ankle takes whatever rotation gives the foot its world rotation.
LegRotations solve_leg(const Leg& leg, const Mat3& pelvis_rotation, const Vec3& pelvis, const Vec3& ankle_target,
                       const Mat3& foot_rotation, const Vec3& knee_direction) {
  const Vec3 hip = pelvis + pelvis_rotation * leg.hip;
  const Vec3 to_target = ankle_target - hip;
  const double knee = leg.knee_for_distance(norm(to_target));
  const Vec3 local_line = normalized(leg.hip_to_ankle(knee));
  // In the thigh's frame the bent knee points along +z; pick the frames' second axes from those directions.
  const Vec3 forward{0, 0, 1};
  const Vec3 e1 = local_line, e2 = normalized(forward - dot(forward, e1) * e1), e3 = cross(e1, e2);
  const Vec3 f1 = normalized(to_target), f2 = normalized(knee_direction - dot(knee_direction, f1) * f1),
             f3 = cross(f1, f2);
  const Mat3 thigh_world = from_columns(f1, f2, f3) * transpose(from_columns(e1, e2, e3));
  LegRotations r;
  r.hip = transpose(pelvis_rotation) * thigh_world;
  r.knee = rot_x(knee);
  r.ankle = transpose(thigh_world * r.knee) * foot_rotation;
  return r;
}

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

void validate(const ChoreographySpec& spec, const torch::Tensor& path, const torch::Tensor& facing) {
  const std::string what = "choreography: ";
  if (spec.frames < 2) throw Error(what + "need at least 2 frames");
  if (!(spec.fps > 0)) throw Error(what + "fps must be positive");
  if (spec.beats_per_bar < 1) throw Error(what + "beats_per_bar must be at least 1");
  if (spec.beat_times.size() < 2) throw Error(what + "need at least 2 beat times");
  for (size_t i = 1; i < spec.beat_times.size(); ++i)
    if (!(spec.beat_times[i] > spec.beat_times[i - 1])) throw Error(what + "beat times must be strictly ascending");
  if (path.dim() != 2 || path.size(0) != spec.frames || path.size(1) != 2)
    throw Error(what + "path must be (frames, 2) = (" + std::to_string(spec.frames) + ", 2)");
  if (facing.dim() != 1 || facing.size(0) != spec.frames)
    throw Error(what + "facing must be (frames) = (" + std::to_string(spec.frames) + ")");
}

}  // namespace

motion::SmplMotion choreograph_dancer(const ChoreographySpec& spec, const torch::Tensor& path,
                                      const torch::Tensor& facing) {
  validate(spec, path, facing);
  const FloorPath floor_path = read_path(path, facing, spec.fps);
  return Dancer(spec, floor_path).dance();
}

}  // namespace troupe::synth
