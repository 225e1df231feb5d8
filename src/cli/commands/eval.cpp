// `troupe eval --generated DIR [--reference DIR|CACHE] [--protocol clean|gcd|bailando] [--music DIR]
// [--out report.json] [--json]`: the paper's metrics for generated group dance against ground
// truth, overall and per dancer count, under a named protocol (docs/metrics.md). Without a
// reference (a user's song has no ground truth), the metrics that need none.
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <memory>

#include "cli/commands.h"
#include "core/atomic_file.h"
#include "eval/clip_report.h"
#include "motion/smpl_body.h"

namespace troupe::cli {

namespace {

struct Column {
  const char* label;
  const char* pointer;  // into a group's "metrics"
};

// TCDiff Table 1's metrics, then the extras of docs/metrics.md.
const std::vector<Column> kPaperColumns = {
    {"FID_k", "/kinetic/fid"}, {"FID_g", "/geometric/fid"}, {"Div_k", "/kinetic/div"},
    {"Div_g", "/geometric/div"}, {"MMC", "/mmc"},           {"PFC", "/pfc"},
    {"GMR", "/gmr/fid"},        {"GMC", "/gmc"},           {"TIF", "/tif/unordered_pairs_per_frame"}};
const std::vector<Column> kExtraColumns = {{"BAS", "/beat_align_bailando"},
                                           {"skate", "/foot_skating/mean"},
                                           {"skate_mps", "/foot_skating/planted_speed_mps"},
                                           {"min_dist", "/root_spacing/minimum_distance"},
                                           {"close", "/root_spacing/close_frame_fraction"},
                                           {"form_mean", "/formation_fidelity/mean_distance"},
                                           {"form_max", "/formation_fidelity/max_distance"},
                                           {"freeze", "/freezing_rate"}};
// Floor paths, and without ground truth the metrics that need none.
const std::vector<Column> kFloorColumns = {{"speed_med", "/floor_motion/speed_median_mps"},
                                           {"speed_p90", "/floor_motion/speed_p90_mps"},
                                           {"accel", "/floor_motion/mean_acceleration_mps2"},
                                           {"off_stage", "/floor_motion/off_stage_fraction"}};
const std::vector<Column> kReferenceFreeColumns = {{"MMC", "/mmc"}, {"PFC", "/pfc"}, {"GMC", "/gmc"},
                                                   {"TIF", "/tif/unordered_pairs_per_frame"}};
constexpr int kLabelWidth = 14, kCellWidth = 10;

// A metric with nothing to score (no music, no requested trajectory, one dancer) shows '-';
// one of a million or more (a distance from a singular covariance) in powers of ten, so that
// the columns stay aligned.
void print_cell(const nlohmann::json& value) {
  std::cout << std::setw(kCellWidth);
  if (value.is_number()) {
    // Rounded first, so that a distance of -1e-12 (identical sets) shows as 0.000, not -0.000.
    const double shown = std::round(value.get<double>() * 1000.0) / 1000.0;
    if (std::abs(shown) >= 1e6) {
      std::cout << std::scientific << std::setprecision(2) << shown;
    } else {
      std::cout << std::fixed << std::setprecision(3) << (shown == 0.0 ? 0.0 : shown);
    }
  } else {
    std::cout << "-";
  }
}

void print_row(const std::string& label, const nlohmann::json& group, const std::vector<Column>& columns) {
  std::cout << std::left << std::setw(kLabelWidth) << label << std::right;
  const auto& metrics = group["metrics"];
  for (const auto& c : columns) {
    const nlohmann::json::json_pointer at(c.pointer);
    print_cell(metrics.contains(at) ? metrics[at] : nlohmann::json());
  }
  std::cout << std::setw(kCellWidth) << group["counts"]["generated_chunks"].get<int64_t>() << "\n";
}

bool scored_against_whole_reference(const nlohmann::json& group) { return group.value("reference_dancers", "") == "all"; }

// One row for all clips, then one per dancer count; '*' marks a count scored against the whole
// reference because the reference had too few clips of it.
void print_table(const nlohmann::json& report, const std::vector<Column>& columns) {
  std::cout << std::setw(kLabelWidth) << "";
  for (const auto& c : columns) std::cout << std::setw(kCellWidth) << c.label;
  std::cout << std::setw(kCellWidth) << "windows" << "\n";
  print_row("all", report["all"], columns);
  for (const auto& [dancers, group] : report["by_dancers"].items())
    print_row(dancers + " dancers" + (scored_against_whole_reference(group) ? "*" : ""), group, columns);
}

void print_input(const char* role, const nlohmann::json& set) {
  std::cout << role << ": " << set["path"].get<std::string>() << " (" << set["kind"].get<std::string>();
  if (set.contains("split")) std::cout << ", split " << set["split"].get<std::string>();
  std::cout << ", " << set["clips"] << " clips)\n";
}

// Every constant as one "key = value" line, nested keys joined by '.', lists of objects (the TIF
// capsules) one element a line.
void print_constants(const nlohmann::json& value, const std::string& key) {
  if (value.is_object()) {
    for (const auto& [name, inner] : value.items()) print_constants(inner, key.empty() ? name : key + "." + name);
  } else if (value.is_array() && !value.empty() && value.front().is_object()) {
    for (size_t i = 0; i < value.size(); ++i) std::cout << "  " << key << "[" << i << "] = " << value[i].dump() << "\n";
  } else {
    std::cout << "  " << key << " = " << value.dump() << "\n";
  }
}

void print_report(const nlohmann::json& report) {
  const auto& protocol = report["protocol"];
  std::cout << "protocol " << protocol["name"].get<std::string>() << ": " << protocol["summary"].get<std::string>()
            << "\n";
  print_input("generated", report["generated"]);
  const bool with_reference = report.contains("reference");
  if (with_reference) print_input("reference", report["reference"]);
  std::cout << "\n";
  print_table(report, with_reference ? kPaperColumns : kReferenceFreeColumns);
  std::cout << "\n";
  print_table(report, kExtraColumns);
  std::cout << "\n";
  print_table(report, kFloorColumns);
  for (const auto& [dancers, why] : report["skipped_dancer_counts"].items())
    std::cout << dancers << " dancers: not scored, " << why.get<std::string>() << "\n";
  const auto& groups = report["by_dancers"];
  if (std::any_of(groups.begin(), groups.end(), scored_against_whole_reference))
    std::cout << "* scored against the whole reference: it has too few clips of that dancer count\n";
  std::cout << "\nprotocol constants:\n";
  print_constants(protocol, "");
}

}  // namespace

void add_eval_command(CLI::App& app, const GlobalOptions&) {
  auto* cmd = app.add_subcommand("eval", "Score generated dances against ground truth (FID, Div, MMC, PFC, GMR, GMC, TIF)");
  struct Options {
    std::string generated, reference, protocol = "clean", music, out, generated_split, reference_split, smpl_model;
    bool json = false;
  };
  auto opt = std::make_shared<Options>();  // outlives this function: CLI11 writes into it at parse time
  cmd->add_option("--generated", opt->generated,
                  "A generate output folder, a folder of them, or a dataset (AIOZ-GDance layout)")
      ->required();
  cmd->add_option("--reference", opt->reference,
                  "Ground truth: a dataset or a prepared cache (without it: only the metrics that need none)");
  cmd->add_option("--protocol", opt->protocol, "clean, gcd or bailando (docs/metrics.md)")->capture_default_str();
  cmd->add_option("--music", opt->music, "Folder of <clip name>.wav for the generated motion (default: its own)");
  cmd->add_option("--generated-split", opt->generated_split,
                  "Split of a generated dataset: train, val, test, all or e.g. val+test (default: the protocol's)");
  cmd->add_option("--reference-split", opt->reference_split, "Split of the reference (default: the protocol's)");
  cmd->add_option("--smpl-model", opt->smpl_model,
                  "SMPL model .npz you are licensed to use: TIF then tests mesh-mesh intersection (default: capsules)");
  cmd->add_option("--out", opt->out, "Also write the JSON report here (atomically)");
  cmd->add_flag("--json", opt->json, "Print the JSON report instead of the tables");
  cmd->callback([opt] {
    eval::Protocol protocol = eval::protocol_named(opt->protocol);
    if (!opt->smpl_model.empty())
      protocol.tif_mesh = std::make_shared<const motion::SmplBody>(motion::read_smpl_body(opt->smpl_model));
    const auto split = [&](const std::string& chosen) { return chosen.empty() ? protocol.reference_split : chosen; };
    const eval::ClipLoadOptions generated{split(opt->generated_split), opt->music, true, protocol.fps};
    const eval::ClipLoadOptions reference{split(opt->reference_split), "", false, protocol.fps};  // no beats needed
    spdlog::info("reading {}{}", opt->generated, opt->reference.empty() ? "" : " and " + opt->reference);
    const eval::ClipSet generated_clips = eval::load_clips(opt->generated, generated);  // its errors first
    const auto report = opt->reference.empty()
                            ? eval::evaluate_clip_set_alone(generated_clips, protocol)
                            : eval::evaluate_clip_sets(generated_clips, eval::load_clips(opt->reference, reference), protocol);
    if (!opt->out.empty()) write_file_atomically(opt->out, [&](std::ostream& out) { out << report.dump(2) << "\n"; });
    if (opt->json) {
      std::cout << report.dump(2) << "\n";
    } else {
      print_report(report);
    }
  });
}

}  // namespace troupe::cli
