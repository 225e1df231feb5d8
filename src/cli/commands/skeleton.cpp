// `troupe skeleton`: the SMPL hierarchy Troupe uses (names, parents, rest offsets), for anyone
// mapping our outputs onto their own rig.
#include <nlohmann/json.hpp>

#include <cstdio>
#include <iostream>
#include <memory>

#include "cli/commands.h"
#include "motion/skeleton.h"

namespace troupe::cli {

namespace {
nlohmann::json skeleton_json(const motion::Skeleton& s) {
  nlohmann::json joints = nlohmann::json::array();
  const auto offsets = s.offsets.accessor<double, 2>();
  for (int64_t j = 0; j < s.num_joints(); ++j)
    joints.push_back({{"index", j},
                      {"name", s.names[j]},
                      {"parent", s.parents[j]},
                      {"offset", {offsets[j][0], offsets[j][1], offsets[j][2]}}});
  return {{"skeleton", "smpl"}, {"up", "y"}, {"units", "m"}, {"joints", joints}};
}
}  // namespace

void add_skeleton_command(CLI::App& app, const GlobalOptions&) {
  auto* cmd = app.add_subcommand("skeleton", "Print the SMPL skeleton (joint names, parents, rest offsets)");
  auto json = std::make_shared<bool>(false);
  cmd->add_flag("--json", *json, "Print JSON");
  cmd->callback([json] {
    const nlohmann::json info = skeleton_json(motion::smpl_skeleton());
    if (*json) {
      std::cout << info.dump(2) << "\n";
      return;
    }
    std::printf("SMPL skeleton, rest offsets from the parent in metres, Y-up\n");
    std::printf("%3s  %-15s %6s  %10s %10s %10s\n", "#", "joint", "parent", "x", "y", "z");
    for (const auto& j : info["joints"])
      std::printf("%3d  %-15s %6d  %10.5f %10.5f %10.5f\n", j["index"].get<int>(),
                  j["name"].get<std::string>().c_str(), j["parent"].get<int>(), j["offset"][0].get<double>(),
                  j["offset"][1].get<double>(), j["offset"][2].get<double>());
  });
}

}  // namespace troupe::cli
