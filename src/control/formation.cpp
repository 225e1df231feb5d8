#include "control/formation.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>

#include "core/error.h"
#include "core/input.h"

namespace troupe::control {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Offset of slot i when n slots are spread `spacing` apart and centred on 0.
double centred(int i, int n, double spacing) { return (i - 0.5 * (n - 1)) * spacing; }

Formation centre_on_origin(Formation f) {
  Point mean;
  for (const Point& p : f) {
    mean.x += p.x / static_cast<double>(f.size());
    mean.y += p.y / static_cast<double>(f.size());
  }
  for (Point& p : f) {
    p.x -= mean.x;
    p.y -= mean.y;
  }
  return f;
}

Formation line(int n, double s) {
  Formation f;
  for (int i = 0; i < n; ++i) f.push_back({centred(i, n, s), 0});
  return f;
}

Formation column(int n, double s) {
  Formation f;
  for (int i = 0; i < n; ++i) f.push_back({0, centred(i, n, s)});
  return f;
}

// Rows a triangular-lattice step apart with the back row in the gaps of the front row, so every
// dancer in the back is seen between two in front.
Formation two_rows(int n, double s) {
  const int front = (n + 1) / 2, back = n - front;
  const double shift = front == back ? 0.5 * s : 0.0;
  Formation f;
  for (int i = 0; i < front; ++i) f.push_back({centred(i, front, s), 0});
  for (int i = 0; i < back; ++i) f.push_back({centred(i, back, s) + shift, s * std::sqrt(3.0) / 2});
  return f;
}

// Two arms running back from a point at the front, 45 degrees off the depth axis, filled left and
// right alternately. An even count splits the point into a pair so the V stays symmetric.
Formation v(int n, double s) {
  const double arm = std::sqrt(0.5) * s;
  const double base = n % 2 == 0 ? 0.5 * s : 0.0;
  Formation f;
  if (n % 2 == 1) f.push_back({0, 0});
  for (int k = n % 2 == 0 ? 0 : 1; static_cast<int>(f.size()) < n; ++k) {
    for (double side : {-1.0, 1.0}) {
      if (static_cast<int>(f.size()) < n) f.push_back({side * (base + k * arm), k * arm});
    }
  }
  return f;
}

// A filled triangle pointing at the audience: row r holds r + 1 dancers on a triangular lattice.
// A partial last row takes the slots nearest its middle, leaving the middle slot empty when that
// keeps the row symmetric.
Formation wedge(int n, double s) {
  Formation f;
  for (int row = 0; static_cast<int>(f.size()) < n; ++row) {
    const int slots = row + 1, take = std::min(slots, n - static_cast<int>(f.size()));
    const bool skip_middle = slots % 2 == 1 && take % 2 == 0;
    std::vector<int> order;
    for (int j = 0; j < slots; ++j) {
      if (!(skip_middle && 2 * j == row)) order.push_back(j);
    }
    std::stable_sort(order.begin(), order.end(),
                     [row](int a, int b) { return std::abs(2 * a - row) < std::abs(2 * b - row); });
    for (int j = 0; j < take; ++j) f.push_back({centred(order[j], slots, s), row * s * std::sqrt(3.0) / 2});
  }
  return f;
}

// Evenly round a circle whose chord between neighbours is the spacing; dancer 0 stands at the front.
Formation circle(int n, double s) {
  if (n == 1) return {{0, 0}};
  const double radius = s / (2 * std::sin(kPi / n));
  Formation f;
  for (int i = 0; i < n; ++i) {
    const double angle = -kPi / 2 + 2 * kPi * i / n;
    f.push_back({radius * std::cos(angle), radius * std::sin(angle)});
  }
  return f;
}

// A 120-degree arc whose ends curve toward the audience; neighbours are a chord `spacing` apart.
Formation arc(int n, double s) {
  if (n == 1) return {{0, 0}};
  const double span = 2 * kPi / 3, step = span / (n - 1);
  const double radius = s / (2 * std::sin(step / 2));
  Formation f;
  for (int i = 0; i < n; ++i) {
    const double angle = kPi / 2 + span / 2 - i * step;
    f.push_back({radius * std::cos(angle), radius * std::sin(angle)});
  }
  return f;
}

// Rows of about sqrt(n) dancers, front row first; a partial back row is centred.
Formation grid(int n, double s) {
  const int cols = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n))));
  Formation f;
  for (int row = 0; static_cast<int>(f.size()) < n; ++row) {
    const int count = std::min(cols, n - static_cast<int>(f.size()));
    for (int c = 0; c < count; ++c) f.push_back({centred(c, count, s), row * s});
  }
  return f;
}

// A square lattice turned 45 degrees, so its natural outline is a diamond with tips at the front,
// back and sides. The n lattice points closest to a centre (in rings of the lattice) are taken:
// around a cell centre for even counts (4 makes the classic front-left-right-back diamond), around
// a lattice point for odd counts (9 makes the 3x3 diamond) and for 2, where a cell centre would
// leave the pair a diagonal apart.
Formation diamond(int n, double s) {
  const double a = s * std::sqrt(0.5);
  const double centre = n % 2 == 1 || n == 2 ? 0.0 : 0.5;
  const int reach = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n)))) + 1;
  struct Candidate {
    double ring, radius;
    Point p;
  };
  std::vector<Candidate> candidates;
  for (int u = -reach; u <= reach; ++u) {
    for (int v = -reach; v <= reach; ++v) {
      const double du = u - centre, dv = v - centre;
      candidates.push_back({std::max(std::abs(du), std::abs(dv)), std::hypot(du, dv), {(u - v) * a, (u + v) * a}});
    }
  }
  std::sort(candidates.begin(), candidates.end(), [](const Candidate& l, const Candidate& r) {
    if (l.ring != r.ring) return l.ring < r.ring;
    if (l.radius != r.radius) return l.radius < r.radius;
    if (std::abs(l.p.x) != std::abs(r.p.x)) return std::abs(l.p.x) < std::abs(r.p.x);
    if (l.p.y != r.p.y) return l.p.y < r.p.y;
    return l.p.x < r.p.x;
  });
  Formation f;
  for (int i = 0; i < n; ++i) f.push_back(candidates[i].p);
  return f;
}

using Builder = std::function<Formation(int, double)>;

const std::vector<std::pair<std::string, Builder>>& presets() {
  static const std::vector<std::pair<std::string, Builder>> table = {
      {"line", line},       {"two_rows", two_rows}, {"v", v},           {"wedge", wedge}, {"circle", circle},
      {"diamond", diamond}, {"grid", grid},         {"column", column}, {"arc", arc}};
  return table;
}

std::string joined_names() {
  std::string out;
  for (const std::string& name : preset_names()) out += (out.empty() ? "" : ", ") + name;
  return out;
}

}  // namespace

const std::vector<std::string>& preset_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (const auto& entry : presets()) out.push_back(entry.first);
    return out;
  }();
  return names;
}

Formation preset_formation(const std::string& name, int dancers, double spacing) {
  if (dancers < 1) throw Error("formation " + quote(name) + ": needs at least 1 dancer, got " + std::to_string(dancers));
  if (!(spacing > 0)) throw Error("formation " + quote(name) + ": spacing must be positive");
  for (const auto& [preset, build] : presets()) {
    if (preset == name) return centre_on_origin(build(dancers, spacing));
  }
  throw Error("unknown formation " + quote(name) + " (valid: " + joined_names() + ")");
}

double distance(const Point& a, const Point& b) { return std::hypot(a.x - b.x, a.y - b.y); }

double min_pairwise_distance(const Formation& formation) {
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < formation.size(); ++i) {
    for (size_t j = i + 1; j < formation.size(); ++j) best = std::min(best, distance(formation[i], formation[j]));
  }
  return best;
}

}  // namespace troupe::control
