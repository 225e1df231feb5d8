#include "export/export.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <utility>

#include "audio/decode.h"
#include "audio/wav_write.h"
#include "core/error.h"
#include "export/blender.h"
#include "export/glb.h"
#include "export/smpl_files.h"
#include "export/trajectories.h"

namespace troupe::exporting {

namespace fs = std::filesystem;

namespace {

const std::vector<std::pair<std::string, Format>> kFormats = {
    {"glb", Format::kGlb},           {"bvh", Format::kBvh},      {"smpl-pkl", Format::kSmplPkl},
    {"amass-npz", Format::kAmassNpz}, {"smplx-npz", Format::kSmplxNpz}, {"npz", Format::kGroupNpz},
    {"csv", Format::kCsv},           {"blend", Format::kBlend},  {"fbx", Format::kFbx}};

constexpr char kBlenderWorkDir[] = ".blender";  // inside the staging folder, removed with it

std::string lowercase(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(), [](unsigned char c) { return std::tolower(c); });
  return text;
}

// Copies a WAV as it is; other formats are decoded and written as mono PCM16 WAV, which every
// tool that opens a GLB's sidecar can play. Refuses audio whose length disagrees with the motion.
void write_sidecar_audio(const std::string& audio_path, const GroupMotion& motion, const fs::path& destination) {
  const audio::Audio music = audio::decode_file(audio_path);
  const double audio_seconds = static_cast<double>(music.samples.size()) / music.sample_rate;
  const double motion_seconds = static_cast<double>(motion.frames()) / motion.fps;
  if (std::fabs(audio_seconds - motion_seconds) > kAudioLengthTolerance)
    fail_file(audio_path, "lasts " + std::to_string(audio_seconds) + " s but the motion lasts " +
                              std::to_string(motion_seconds) + " s (they may differ by at most " +
                              std::to_string(kAudioLengthTolerance) + " s)");
  if (lowercase(fs::path(audio_path).extension().string()) == ".wav")
    fs::copy_file(audio_path, destination, fs::copy_options::overwrite_existing);
  else
    audio::write_wav_pcm16(destination.string(), music.samples, music.sample_rate);
}

// Writes `format`'s files into `dir`, returning their names.
std::vector<std::string> write_format(Format format, const GroupMotion& motion, const fs::path& dir,
                                      const ExportOptions& options) {
  const std::string& name = options.name;
  auto per_dancer = [&](const std::string& suffix, auto write) {
    std::vector<std::string> files;
    for (int64_t c = 0; c < motion.dancers(); ++c) {
      files.push_back(name + "_dancer" + std::to_string(c) + suffix);
      write((dir / files.back()).string(), c);
    }
    return files;
  };
  switch (format) {
    case Format::kGlb:
      write_glb((dir / (name + ".glb")).string(), motion);
      if (options.audio_path.empty()) return {name + ".glb"};
      write_sidecar_audio(options.audio_path, motion, dir / (name + ".wav"));
      return {name + ".glb", name + ".wav"};
    case Format::kBvh:
      return per_dancer(".bvh", [&](const std::string& path, int64_t c) { write_bvh(path, motion, c, options.bvh); });
    case Format::kSmplPkl:
      return per_dancer(".pkl", [&](const std::string& path, int64_t c) { write_aistpp_pkl(path, motion, c); });
    case Format::kAmassNpz:
      return per_dancer("_amass.npz", [&](const std::string& path, int64_t c) { write_amass_npz(path, motion, c); });
    case Format::kSmplxNpz:
      return per_dancer("_smplx.npz", [&](const std::string& path, int64_t c) { write_smplx_npz(path, motion, c); });
    case Format::kGroupNpz:
      write_group_motion((dir / (name + ".npz")).string(), motion);
      return {name + ".npz"};
    case Format::kCsv:
      write_trajectories_csv((dir / (name + "_trajectories.csv")).string(), motion.smpl.trans, motion.fps);
      write_trajectories_json((dir / (name + "_trajectories.json")).string(), motion.smpl.trans, motion.fps);
      return {name + "_trajectories.csv", name + "_trajectories.json"};
    case Format::kBlend:
    case Format::kFbx:
      break;  // write_blender_formats: one Blender run for both
  }
  return {};
}

// The .blend and the FBX that `formats` asks for, from one Blender run; returns their names.
std::vector<std::string> write_blender_formats(const std::vector<Format>& formats, const GroupMotion& motion,
                                               const fs::path& dir, const ExportOptions& options) {
  const auto wanted = [&](Format format) { return std::find(formats.begin(), formats.end(), format) != formats.end(); };
  BlenderFiles files;
  files.names = options.bvh.names;
  std::vector<std::string> names;
  if (wanted(Format::kBlend)) {
    names.push_back(options.name + ".blend");
    files.blend = (dir / names.back()).string();
  }
  if (wanted(Format::kFbx)) {
    names.push_back(options.name + ".fbx");
    files.fbx = (dir / names.back()).string();
  }
  if (names.empty()) return {};
  const fs::path work = dir / kBlenderWorkDir;
  fs::create_directories(work);
  if (!options.audio_path.empty() && !files.blend.empty()) {
    files.audio_wav = (work / "music.wav").string();
    write_sidecar_audio(options.audio_path, motion, files.audio_wav);
  }
  write_with_blender(motion, files, work.string());
  fs::remove_all(work);
  return names;
}

// The folder itself, whether or not the user typed a trailing slash.
fs::path folder_path(const std::string& dir) {
  fs::path path = fs::path(dir).lexically_normal();
  return path.has_filename() ? path : path.parent_path();
}

}  // namespace

bool needs_blender(Format format) { return format == Format::kBlend || format == Format::kFbx; }

std::vector<Format> formats_named(const std::string& name) {
  if (name == "all") {
    const bool with_blender = blender_available();
    std::vector<Format> all;
    for (const auto& entry : kFormats)
      if (with_blender || !needs_blender(entry.second)) all.push_back(entry.second);
    return all;
  }
  for (const auto& entry : kFormats) {
    if (entry.first != name) continue;
    if (needs_blender(entry.second) && !blender_available())
      throw Error("--to " + name + ": " + blender_missing_problem());
    return {entry.second};
  }
  std::string known;
  for (const std::string& n : format_names()) known += (known.empty() ? "" : ", ") + n;
  throw Error("unknown export format '" + name + "' (expected one of " + known + ")");
}

const std::vector<std::string>& format_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const auto& entry : kFormats) n.push_back(entry.first);
    n.push_back("all");
    return n;
  }();
  return names;
}

std::vector<std::string> export_motion(const GroupMotion& motion, const std::string& out_dir,
                                       const ExportOptions& options) {
  const fs::path out = folder_path(out_dir);
  const fs::path staging = out.string() + ".partial";
  std::vector<std::string> written;
  try {
    fs::remove_all(staging);
    fs::create_directories(staging);
    std::vector<std::string> names;
    for (Format format : options.formats)
      for (std::string& file : write_format(format, motion, staging, options)) names.push_back(std::move(file));
    for (std::string& file : write_blender_formats(options.formats, motion, staging, options))
      names.push_back(std::move(file));
    fs::create_directories(out);
    for (const std::string& file : names) {
      fs::rename(staging / file, out / file);
      written.push_back((out / file).string());
    }
    fs::remove(staging);
  } catch (const fs::filesystem_error& e) {
    std::error_code ignored;
    fs::remove_all(staging, ignored);
    fail_file(out.string(), e.code().message());
  } catch (...) {
    std::error_code ignored;
    fs::remove_all(staging, ignored);
    throw;
  }
  return written;
}

}  // namespace troupe::exporting
