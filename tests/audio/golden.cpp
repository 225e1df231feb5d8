#include "golden.h"

#include <cmath>
#include <fstream>
#include <sstream>

namespace troupe::audio::testing {

std::string golden_dir() { return std::string(TROUPE_SHARED_DIR) + "/audio_golden_librosa092"; }

const nlohmann::json& manifest() {
  static const nlohmann::json m = [] {
    std::ifstream in(golden_dir() + "/manifest.json");
    if (!in) throw std::runtime_error("golden manifest missing under " + golden_dir());
    return nlohmann::json::parse(in);
  }();
  return m;
}

const nlohmann::json& golden_info(const std::string& signal, const std::string& recipe) {
  return manifest().at("signals").at(signal).at(recipe);
}

Audio golden_wav(const std::string& signal) { return decode_file(golden_dir() + "/" + signal + ".wav"); }

NpyArray golden_array(const std::string& signal, const std::string& name) {
  return read_npy(golden_dir() + "/" + signal + "__" + name + ".npy");
}

namespace {
::testing::AssertionResult compare(const std::vector<double>& actual, const std::vector<double>& expected,
                                   double rel, double abs) {
  if (actual.size() != expected.size()) {
    return ::testing::AssertionFailure() << "size " << actual.size() << " != expected " << expected.size();
  }
  size_t worst = 0, failures = 0;
  double worst_excess = -INFINITY;
  for (size_t i = 0; i < actual.size(); ++i) {
    const double diff = std::abs(actual[i] - expected[i]);
    const double allowed = abs + rel * std::abs(expected[i]);
    if (!(diff <= allowed)) ++failures;
    const double excess = std::isnan(diff) ? INFINITY : diff - allowed;
    if (excess > worst_excess) {
      worst_excess = excess;
      worst = i;
    }
  }
  std::ostringstream msg;
  msg << "worst at index " << worst << ": actual " << actual[worst] << ", expected " << expected[worst] << " ("
      << failures << " of " << actual.size() << " outside tolerance)";
  if (failures == 0) return ::testing::AssertionSuccess() << msg.str();
  return ::testing::AssertionFailure() << msg.str();
}
}  // namespace

::testing::AssertionResult near_abs(const std::vector<double>& actual, const std::vector<double>& expected, double tol) {
  return compare(actual, expected, 0.0, tol);
}

::testing::AssertionResult near_rel(const std::vector<double>& actual, const std::vector<double>& expected, double tol,
                                    double floor) {
  return compare(actual, expected, tol, floor);
}

std::vector<double> to_doubles(const std::vector<float>& v) { return std::vector<double>(v.begin(), v.end()); }

std::vector<size_t> to_frames(const nlohmann::json& list) { return list.get<std::vector<size_t>>(); }

}  // namespace troupe::audio::testing
