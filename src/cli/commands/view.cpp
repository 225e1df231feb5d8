// `troupe view DIR` and `troupe render DIR --png OUT.png`: look at a generated dance. DIR holds
// motion.npz (export/motion_file.h) and usually the music; view writes
// DIR/viewer.html when it is missing (or with --rebuild), prints its file:// URL and opens it when a
// display is available; render draws the dancers' floor paths as a PNG.
#include <spawn.h>
#include <spdlog/spdlog.h>
#include <sys/wait.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <memory>
#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "core/error.h"
#include "export/motion_file.h"
#include "generate/output.h"
#include "motion/skeleton.h"
#include "viewer/floor_plot.h"
#include "viewer/png.h"
#include "viewer/viewer_page.h"

extern char** environ;

namespace troupe::cli {

namespace {
namespace fs = std::filesystem;

constexpr const char* kMotionFile = "motion.npz";
constexpr const char* kViewerFile = "viewer.html";

// DIR, or a motion .npz given directly (then its folder plays the role of DIR).
struct MotionSource {
  fs::path dir, motion;
};

MotionSource locate_motion(const std::string& input) {
  const fs::path path(input);
  if (fs::is_regular_file(path)) return {path.parent_path().empty() ? fs::path(".") : path.parent_path(), path};
  if (!fs::is_directory(path)) fail_file(input, "no such folder");
  return {path, path / kMotionFile};
}

// A music file beside the motion for the page to play: music.wav if present, else the first audio
// file by name.
std::string find_music(const fs::path& dir) {
  if (fs::is_regular_file(dir / "music.wav")) return "music.wav";
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir)) {
    std::string ext = entry.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    if (entry.is_regular_file() && (ext == ".wav" || ext == ".mp3" || ext == ".ogg" || ext == ".flac"))
      names.push_back(entry.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names.empty() ? "" : names.front();
}

std::vector<float> to_floats(const torch::Tensor& tensor) {
  const torch::Tensor flat = tensor.to(torch::kFloat32).contiguous().reshape({-1});
  return {flat.data_ptr<float>(), flat.data_ptr<float>() + flat.numel()};
}

viewer::ViewerScene load_scene(const MotionSource& source) {
  const std::string where = source.motion.string();
  if (!fs::exists(source.motion)) fail_file(where, "not found (troupe view/render need a motion.npz)");
  const exporting::GroupMotion motion = exporting::read_motion_input(where);
  viewer::ViewerScene scene;
  scene.title = fs::weakly_canonical(source.dir).filename().string();
  if (scene.title.empty()) scene.title = "Troupe";
  scene.dancers = static_cast<int>(motion.dancers());
  scene.frames = static_cast<int>(motion.frames());
  scene.fps = motion.fps;
  scene.parents = motion::smpl_skeleton().parents;
  scene.joints = to_floats(motion.joints);
  for (float c : to_floats(motion.contacts)) scene.contacts.push_back(c > 0.5f ? 1 : 0);
  scene.audio_file = find_music(source.dir);
  // An edited dance's report.json says what `troupe edit` regenerated.
  std::ifstream report_file(source.dir / "report.json");
  const auto report = nlohmann::json::parse(report_file, nullptr, false);
  if (report_file && report.is_object()) scene.edits = generate::edited_spans(report, scene.dancers, scene.frames);
  return scene;
}

std::string read_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail_file(path.string(), "cannot read");
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// file:// URL of an absolute path, percent-encoding what a URL cannot hold as is (spaces, '#', ...).
std::string file_url(const fs::path& path) {
  std::string url = "file://";
  for (unsigned char ch : fs::absolute(path).lexically_normal().string()) {
    if (std::isalnum(ch) || std::strchr("/-._~", ch)) {
      url += static_cast<char>(ch);
    } else {
      char escaped[4];
      std::snprintf(escaped, sizeof(escaped), "%%%02X", ch);
      url += escaped;
    }
  }
  return url;
}

bool has_display() { return std::getenv("DISPLAY") || std::getenv("WAYLAND_DISPLAY"); }

// Starts xdg-open without a shell (no quoting problems) and without waiting for the browser.
void open_in_browser(const std::string& url) {
  char* argv[] = {const_cast<char*>("xdg-open"), const_cast<char*>(url.c_str()), nullptr};
  pid_t pid = 0;
  if (posix_spawnp(&pid, "xdg-open", nullptr, nullptr, argv, environ) != 0) {
    spdlog::warn("could not run xdg-open; open the URL above in a browser");
    return;
  }
  int status = 0;
  waitpid(pid, &status, 0);  // xdg-open hands the URL over and returns at once
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) spdlog::warn("xdg-open failed; open the URL above in a browser");
}

struct ViewOptions {
  std::string input;
  bool rebuild = false;
  bool no_open = false;
  bool embed_audio = false;
  double min_distance = 0.5;
};

void run_view(const ViewOptions& opt) {
  const MotionSource source = locate_motion(opt.input);
  const fs::path page = source.dir / kViewerFile;
  if (opt.rebuild || !fs::exists(page)) {
    viewer::ViewerScene scene = load_scene(source);
    scene.min_distance = opt.min_distance;
    if (opt.embed_audio && !scene.audio_file.empty()) {
      scene.audio_wav = read_bytes(source.dir / scene.audio_file);
      scene.audio_file.clear();
    }
    viewer::write_viewer(page.string(), scene);
    spdlog::info("wrote {} ({} dancers, {} frames{})", page.string(), scene.dancers, scene.frames,
                 scene.audio_file.empty() && scene.audio_wav.empty() ? ", no music" : "");
  }
  const std::string url = file_url(page);
  std::cout << url << "\n";
  if (!opt.no_open && has_display()) open_in_browser(url);
}

void add_view_subcommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("view", "Write (if needed) and open DIR/viewer.html, the dance with its music");
  auto opt = std::make_shared<ViewOptions>();  // outlives this function: CLI11 writes into it at parse time
  cmd->add_option("dir", opt->input, "Generation output folder with motion.npz (or the .npz itself)")->required();
  cmd->add_flag("--rebuild", opt->rebuild, "Write viewer.html again even if it exists");
  cmd->add_flag("--no-open", opt->no_open, "Only print the file:// URL");
  cmd->add_flag("--embed-audio", opt->embed_audio, "Put a WAV into the page instead of linking the file beside it");
  cmd->add_option("--min-distance", opt->min_distance, "Highlight root pairs closer than this (m)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->callback([opt] { run_view(*opt); });
}

void add_render_subcommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("render", "Plot the dancers' floor paths of DIR/motion.npz as a PNG");
  struct Options {
    std::string input, png;
    int size = 800;
  };
  auto opt = std::make_shared<Options>();
  cmd->add_option("dir", opt->input, "Generation output folder with motion.npz (or the .npz itself)")->required();
  cmd->add_option("--png", opt->png, "Output PNG file")->required();
  cmd->add_option("--size", opt->size, "Width and height in pixels")
      ->check(CLI::Range(64, 8192))
      ->capture_default_str();
  cmd->callback([opt] {
    const viewer::ViewerScene scene = load_scene(locate_motion(opt->input));
    viewer::write_png(opt->png, viewer::render_floor_plot(viewer::floor_paths(scene), opt->size));
    spdlog::info("wrote {} ({} dancers, {} x {} px)", opt->png, scene.dancers, opt->size, opt->size);
  });
}

}  // namespace

void add_view_command(CLI::App& app, const GlobalOptions&) {
  add_view_subcommand(app);
  add_render_subcommand(app);
}

}  // namespace troupe::cli
