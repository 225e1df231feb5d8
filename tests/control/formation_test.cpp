#include "control/formation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "core/error.h"

namespace troupe::control {
namespace {

Point centroid(const Formation& f) {
  Point c;
  for (const Point& p : f) c = {c.x + p.x / f.size(), c.y + p.y / f.size()};
  return c;
}

TEST(Formation, EveryPresetIsCentredWithNearestNeighboursExactlyOneSpacingApart) {
  for (const std::string& name : preset_names()) {
    for (double spacing : {1.0, 1.35}) {
      for (int n = 1; n <= 10; ++n) {
        SCOPED_TRACE(name + " n=" + std::to_string(n) + " spacing=" + std::to_string(spacing));
        const Formation f = preset_formation(name, n, spacing);
        ASSERT_EQ(f.size(), static_cast<size_t>(n));
        EXPECT_NEAR(centroid(f).x, 0, 1e-9);
        EXPECT_NEAR(centroid(f).y, 0, 1e-9);
        if (n >= 2) {
          EXPECT_NEAR(min_pairwise_distance(f), spacing, 1e-9);
        }
      }
    }
  }
}

TEST(Formation, LargerGroupsStillKeepTheSpacing) {
  for (const std::string& name : preset_names()) {
    for (int n = 11; n <= 16; ++n) {
      EXPECT_NEAR(min_pairwise_distance(preset_formation(name, n)), 1.0, 1e-9) << name << n;
    }
  }
}

TEST(Formation, AtLeastTheDocumentedPresetsExist) {
  const std::set<std::string> names(preset_names().begin(), preset_names().end());
  for (const char* wanted : {"line", "two_rows", "v", "wedge", "circle", "diamond", "grid", "column", "arc"}) {
    EXPECT_TRUE(names.count(wanted)) << wanted;
  }
}

std::set<long> distinct_rows(const Formation& f) {
  std::set<long> rows;
  for (const Point& p : f) rows.insert(std::lround(p.y * 1000));
  return rows;
}

TEST(Formation, ShapesLookLikeTheirNames) {
  EXPECT_EQ(distinct_rows(preset_formation("line", 6)).size(), 1u);
  EXPECT_EQ(distinct_rows(preset_formation("two_rows", 7)).size(), 2u);
  EXPECT_EQ(distinct_rows(preset_formation("grid", 9)).size(), 3u);
  EXPECT_EQ(distinct_rows(preset_formation("column", 5)).size(), 5u);
  // The classic four-dancer diamond: one at the front, one at the back, one on each side.
  const Formation diamond = preset_formation("diamond", 4);
  EXPECT_EQ(distinct_rows(diamond).size(), 3u);
  // V and wedge point at the audience (-y): the front-most dancer is alone in the middle.
  for (const char* name : {"v", "wedge"}) {
    const Formation f = preset_formation(name, 5);
    const Point front = *std::min_element(f.begin(), f.end(), [](Point a, Point b) { return a.y < b.y; });
    EXPECT_NEAR(front.x, 0, 1e-9) << name;
  }
  // The arc's ends come toward the audience.
  const Formation arc = preset_formation("arc", 5);
  EXPECT_LT(arc.front().y, arc[2].y);
  EXPECT_LT(arc.back().y, arc[2].y);
  // Circle: everybody equally far from the centre.
  for (const Point& p : preset_formation("circle", 7)) {
    EXPECT_NEAR(std::hypot(p.x, p.y), 1 / (2 * std::sin(M_PI / 7)), 1e-9);
  }
}

TEST(Formation, UnknownNameListsTheValidOnes) {
  try {
    preset_formation("hexagon", 4);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("hexagon"), std::string::npos);
    for (const std::string& name : preset_names()) EXPECT_NE(message.find(name), std::string::npos) << name;
  }
  EXPECT_THROW(preset_formation("line", 0), Error);
  EXPECT_THROW(preset_formation("line", 3, -1), Error);
}

TEST(Formation, MinPairwiseDistanceOfFewerThanTwoIsInfinite) {
  EXPECT_TRUE(std::isinf(min_pairwise_distance({})));
  EXPECT_TRUE(std::isinf(min_pairwise_distance({{1, 2}})));
  EXPECT_DOUBLE_EQ(min_pairwise_distance({{0, 0}, {3, 4}, {10, 0}}), 5.0);
}

}  // namespace
}  // namespace troupe::control
