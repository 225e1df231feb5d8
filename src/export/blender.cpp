#include "export/blender.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "core/atomic_file.h"
#include "core/error.h"
#include "export/glb.h"
#include "motion/skeleton.h"

extern char** environ;

namespace troupe::exporting {

extern const char kBlenderScript[];  // troupe_blender.py, embedded by src/export/CMakeLists.txt

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr char kReasonMark[] = "troupe_blender: ";  // how the script starts the line saying why it failed

std::string blender_on_path() {
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "");
  for (std::string dir; std::getline(dirs, dir, ':');) {
    const fs::path candidate = fs::path(dir.empty() ? "." : dir) / "blender";
    std::error_code ignored;
    if (fs::is_regular_file(candidate, ignored) && ::access(candidate.c_str(), X_OK) == 0) return candidate.string();
  }
  return {};
}

// Each axis's lowest and highest joint over every dancer and frame (Z-up, as Blender's world).
json joint_bounds(const GroupMotion& motion) {
  const auto points = motion.joints.reshape({-1, 3});
  const auto low = points.amin(0), high = points.amax(0);
  json bounds = json::array({json::array(), json::array()});
  for (int k = 0; k < 3; ++k) {
    bounds[0].push_back(low[k].item<double>());
    bounds[1].push_back(high[k].item<double>());
  }
  return bounds;
}

json bone_names(JointNaming naming) {
  const motion::Skeleton& skeleton = motion::smpl_skeleton();
  json names = json::object();
  for (int j = 0; j < skeleton.num_joints(); ++j) names[skeleton.names[j]] = joint_names(naming)[j];
  return names;
}

// Runs `argv` with stdin empty and stdout and stderr into `log`; returns its exit code, -1 when it
// could not start or did not exit by itself.
int run_logged(const std::vector<std::string>& args, const fs::path& log) {
  std::vector<char*> argv;
  for (const std::string& arg : args) argv.push_back(const_cast<char*>(arg.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  pid_t pid = 0;
  const int started = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (started != 0) return -1;
  int status = 0;
  if (waitpid(pid, &status, 0) != pid || !WIFEXITED(status)) return -1;
  return WEXITSTATUS(status);
}

// Blender's own closing lines, which say nothing about the cause.
bool is_epilogue(const std::string& line) {
  return line.rfind("Error: script failed", 0) == 0 || line.rfind("Blender quit", 0) == 0;
}

// Why Blender failed: the script's own line, else the last line it printed before its closing
// ones (a Python exception's "SomeError: ...").
std::string failure_reason(const fs::path& log) {
  std::ifstream in(log);
  std::string reason = "no output", line;
  while (std::getline(in, line)) {
    if (line.rfind(kReasonMark, 0) == 0) return line.substr(sizeof(kReasonMark) - 1);
    if (line.find_first_not_of(" \t") != std::string::npos && !is_epilogue(line)) reason = line;
  }
  return reason;
}

}  // namespace

bool blender_available() { return !blender_on_path().empty(); }

std::string blender_missing_problem() {
  return "needs Blender, and there is no 'blender' on PATH (Debian: apt-get install blender)";
}

void write_with_blender(const GroupMotion& motion, const BlenderFiles& files, const std::string& work_dir) {
  const std::string& named = files.blend.empty() ? files.fbx : files.blend;
  const std::string blender = blender_on_path();
  if (blender.empty()) fail_file(named, blender_missing_problem());
  const fs::path work = fs::absolute(work_dir);  // Blender refuses relative paths to save to
  fs::create_directories(work);
  const fs::path script = work / "troupe_blender.py", job_path = work / "job.json", log = work / "blender.log";
  write_file_atomically(script.string(), [](std::ostream& out) { out << kBlenderScript; });
  write_glb((work / "dance.glb").string(), motion);
  const json job = {{"glb", (work / "dance.glb").string()},
                    {"audio", files.audio_wav.empty() ? "" : fs::absolute(files.audio_wav).string()},
                    {"fps", motion.fps},
                    {"frames", motion.frames()},
                    {"bone_names", bone_names(files.names)},
                    {"bounds", joint_bounds(motion)},
                    {"blend", files.blend.empty() ? "" : (work / "dance.blend").string()},
                    {"fbx", files.fbx.empty() ? "" : (work / "dance.fbx").string()}};
  write_file_atomically(job_path.string(), [&](std::ostream& out) { out << job.dump(1) << "\n"; });
  const int code = run_logged({blender, "-b", "--factory-startup", "--python-exit-code", "1", "--python",
                               script.string(), "--", job_path.string()},
                              log);
  if (code != 0) fail_file(named, "Blender (" + blender + ") failed: " + failure_reason(log));
  if (!files.blend.empty()) fs::rename(work / "dance.blend", files.blend);
  if (!files.fbx.empty()) fs::rename(work / "dance.fbx", files.fbx);
}

}  // namespace troupe::exporting
