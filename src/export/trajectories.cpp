#include "export/trajectories.h"

#include <cstdio>
#include <nlohmann/json.hpp>

#include "core/atomic_file.h"

namespace troupe::exporting {

void write_trajectories_csv(const std::string& path, const GroupMotion& motion) {
  const auto trans = motion.smpl.trans.contiguous();
  const auto root = trans.accessor<double, 3>();
  write_file_atomically(path, [&](std::ostream& out) {
    out << "dancer,frame,time,x,y\n";
    char row[128];
    for (int64_t c = 0; c < motion.dancers(); ++c)
      for (int64_t t = 0; t < motion.frames(); ++t) {
        std::snprintf(row, sizeof(row), "%lld,%lld,%.6f,%.6f,%.6f\n", static_cast<long long>(c),
                      static_cast<long long>(t), static_cast<double>(t) / motion.fps, root[c][t][0], root[c][t][1]);
        out << row;
      }
  });
}

void write_trajectories_json(const std::string& path, const GroupMotion& motion) {
  nlohmann::json dancers = nlohmann::json::array();
  for (int64_t c = 0; c < motion.dancers(); ++c) {
    const auto floor = motion.smpl.trans[c].contiguous();
    const auto xy = floor.accessor<double, 2>();
    std::vector<double> x(motion.frames()), y(motion.frames());
    for (int64_t t = 0; t < motion.frames(); ++t) {
      x[t] = xy[t][0];
      y[t] = xy[t][1];
    }
    dancers.push_back({{"dancer", c}, {"x", x}, {"y", y}});
  }
  const nlohmann::json doc = {
      {"fps", motion.fps}, {"units", "m"}, {"up", "z"}, {"frames", motion.frames()}, {"dancers", dancers}};
  write_file_atomically(path, [&](std::ostream& out) { out << doc.dump() << "\n"; });
}

}  // namespace troupe::exporting
