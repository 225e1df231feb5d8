#include "cli/commands.h"
#include "core/error.h"
#include "model/common/device.h"

namespace troupe::cli {

void add_device_option(CLI::App& cmd, std::string& device) {
  cmd.add_option("--device", device, "cpu, cuda or cuda:N (CUDA needs a CUDA build of libtorch; untested so far)")
      ->check(CLI::Validator(
          [](const std::string& text) {
            try {
              model::parse_device(text);
              return std::string();
            } catch (const Error& e) {
              return std::string(e.what());
            }
          },
          "DEVICE"))
      ->capture_default_str();
}

}  // namespace troupe::cli
