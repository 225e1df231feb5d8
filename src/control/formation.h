#pragma once
// Group formations on the floor plane. Coordinates are metres in the world's x-y plane (Z up);
// the audience is at -y, so "front" means smaller y and dancers face -y.
#include <string>
#include <vector>

namespace troupe::control {

struct Point {
  double x = 0, y = 0;
};

// One floor position per dancer, indexed by dancer.
using Formation = std::vector<Point>;

// The preset names preset_formation() accepts: line, two_rows, v, wedge, circle, diamond, grid,
// column, arc.
const std::vector<std::string>& preset_names();

// A preset for `dancers` dancers, centred on the origin (centroid at 0). `spacing` is the
// nearest-neighbour distance: the closest two dancers stand exactly `spacing` apart. Unknown names
// and non-positive counts or spacings throw troupe::Error.
Formation preset_formation(const std::string& name, int dancers, double spacing = 1.0);

// The smallest distance between two dancers; +infinity for fewer than two.
double min_pairwise_distance(const Formation& formation);

double distance(const Point& a, const Point& b);

}  // namespace troupe::control
