// `troupe export MOTION --to FORMAT --out DIR`: a motion.npz (or a dataset sequence .pkl) as files
// that open in animators' tools. Formats and file names: src/export/export.h, docs/exports.md.
#include "export/export.h"

#include <spdlog/spdlog.h>

#include <filesystem>
#include <map>
#include <memory>

#include "cli/commands.h"

namespace troupe::cli {

void add_export_command(CLI::App& app, const GlobalOptions&) {
  auto* cmd = app.add_subcommand(
      "export", "Export a motion as GLB, BVH, SMPL pkl/npz, SMPL-X npz, trajectory CSV/JSON, .blend or FBX");
  struct Options {
    std::string motion_path, format = "all", out_dir, audio_path, units = "m", names = "smpl";
  };
  auto opt = std::make_shared<Options>();  // outlives this function: CLI11 writes into it at parse time
  cmd->add_option("motion", opt->motion_path, "motion.npz, or a dataset sequence motions_smpl/<seq>.pkl")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--to", opt->format, "Format")
      ->check(CLI::IsMember(exporting::format_names()))
      ->capture_default_str();
  cmd->add_option("--out", opt->out_dir, "Output folder (created; same-named files are replaced)")->required();
  cmd->add_option("--audio", opt->audio_path, "The music, copied beside the GLB as <name>.wav and into the .blend")
      ->check(CLI::ExistingFile);
  cmd->add_option("--units", opt->units, "BVH lengths: m or cm")
      ->check(CLI::IsMember({"m", "cm"}))
      ->capture_default_str();
  cmd->add_option("--names", opt->names, "Joint names in the BVH, .blend and FBX: smpl or mixamo")
      ->check(CLI::IsMember({"smpl", "mixamo"}))
      ->capture_default_str();
  cmd->callback([opt] {
    exporting::ExportOptions options;
    options.formats = exporting::formats_named(opt->format);
    options.name = std::filesystem::path(opt->motion_path).stem().string();
    options.audio_path = opt->audio_path;
    options.bvh.units = opt->units == "cm" ? exporting::LengthUnit::kCentimetres : exporting::LengthUnit::kMetres;
    options.bvh.names = opt->names == "mixamo" ? exporting::JointNaming::kMixamo : exporting::JointNaming::kSmpl;
    const exporting::GroupMotion motion = exporting::read_motion_input(opt->motion_path);
    spdlog::info("{}: {} dancers, {} frames at {} fps", opt->motion_path, motion.dancers(), motion.frames(),
                 motion.fps);
    for (const std::string& file : exporting::export_motion(motion, opt->out_dir, options))
      spdlog::info("wrote {}", file);
  });
}

}  // namespace troupe::cli
