// `troupe inspect FILE.npy`: shape and value range of an array file (features, motion, goldens).
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <memory>

#include "cli/commands.h"
#include "core/npy.h"

namespace troupe::cli {

namespace {
nlohmann::json describe(const NpyArray& a) {
  size_t non_finite = 0;
  double lo = INFINITY, hi = -INFINITY;
  for (double v : a.data) {
    if (!std::isfinite(v)) {
      ++non_finite;
      continue;
    }
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  nlohmann::json j;
  j["shape"] = a.shape;
  j["size"] = a.size();
  j["non_finite"] = non_finite;
  if (non_finite < a.size()) {
    j["min"] = lo;
    j["max"] = hi;
  }
  return j;
}
}  // namespace

void add_inspect_command(CLI::App& app, const GlobalOptions&) {
  auto* cmd = app.add_subcommand("inspect", "Show the shape and value range of a .npy array");
  struct Options {
    std::string path;
    bool json = false;
  };
  auto opt = std::make_shared<Options>();  // outlives this function: CLI11 writes into it at parse time
  cmd->add_option("file", opt->path, "The .npy file")->required();
  cmd->add_flag("--json", opt->json, "Print JSON");
  cmd->callback([opt] {
    const nlohmann::json info = describe(read_npy(opt->path));
    if (opt->json) {
      std::cout << info.dump(2) << "\n";
      return;
    }
    std::cout << opt->path << ": shape (";
    for (size_t i = 0; i < info["shape"].size(); ++i) std::cout << (i ? ", " : "") << info["shape"][i];
    std::cout << ")";
    if (info.contains("min")) std::cout << ", min " << info["min"] << ", max " << info["max"];
    std::cout << ", non-finite " << info["non_finite"] << "\n";
  });
}

}  // namespace troupe::cli
