#include "cli/commands.h"

namespace troupe::cli {

void add_device_option(CLI::App& cmd, std::string& device) {
  cmd.add_option("--device", device, "cpu, cuda or cuda:N (CUDA needs a CUDA build of libtorch; untested so far)")
      ->capture_default_str();
}

}  // namespace troupe::cli
