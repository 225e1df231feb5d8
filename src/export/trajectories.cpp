#include "export/trajectories.h"

#include <cstdio>
#include <nlohmann/json.hpp>

#include "core/atomic_file.h"

namespace troupe::exporting {

void write_trajectories_csv(const std::string& path, const torch::Tensor& floor, double fps) {
  const auto xy = floor.to(torch::kFloat64).contiguous();
  const auto root = xy.accessor<double, 3>();
  write_file_atomically(path, [&](std::ostream& out) {
    out << "dancer,frame,time,x,y\n";
    char row[128];
    for (int64_t c = 0; c < xy.size(0); ++c)
      for (int64_t t = 0; t < xy.size(1); ++t) {
        std::snprintf(row, sizeof(row), "%lld,%lld,%.6f,%.6f,%.6f\n", static_cast<long long>(c),
                      static_cast<long long>(t), static_cast<double>(t) / fps, root[c][t][0], root[c][t][1]);
        out << row;
      }
  });
}

void write_trajectories_json(const std::string& path, const torch::Tensor& floor, double fps) {
  const auto xy = floor.to(torch::kFloat64).contiguous();
  const auto root = xy.accessor<double, 3>();
  nlohmann::json dancers = nlohmann::json::array();
  for (int64_t c = 0; c < xy.size(0); ++c) {
    std::vector<double> x(xy.size(1)), y(xy.size(1));
    for (int64_t t = 0; t < xy.size(1); ++t) {
      x[t] = root[c][t][0];
      y[t] = root[c][t][1];
    }
    dancers.push_back({{"dancer", c}, {"x", x}, {"y", y}});
  }
  const nlohmann::json doc = {
      {"fps", fps}, {"units", "m"}, {"up", "z"}, {"frames", xy.size(1)}, {"dancers", dancers}};
  write_file_atomically(path, [&](std::ostream& out) { out << doc.dump() << "\n"; });
}

}  // namespace troupe::exporting
