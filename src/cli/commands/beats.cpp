// `troupe beats IN [--json]`: tempo and beat times of a whole file, by EDGE's recipe (librosa's
// tempo estimate and Ellis DP beat tracker on the 30-fps onset envelope).
#include <nlohmann/json.hpp>

#include <iostream>
#include <memory>

#include "audio/features.h"
#include "cli/commands.h"

namespace troupe::cli {

void add_beats_command(CLI::App& app, const GlobalOptions&) {
  auto* cmd = app.add_subcommand("beats", "Estimate the tempo (BPM) and beat times (s) of an audio file");
  struct Options {
    std::string input;
    bool json = false;
  };
  auto opt = std::make_shared<Options>();  // outlives this function: CLI11 writes into it at parse time
  cmd->add_option("input", opt->input, "Audio file (wav, flac, ogg, mp3; any rate and channel count)")->required();
  cmd->add_flag("--json", opt->json, "Print JSON");
  cmd->callback([opt] {
    const audio::BeatTrack track = audio::file_beats(opt->input);
    std::vector<double> times;
    for (size_t frame : track.beats) times.push_back(static_cast<double>(frame) / audio::kEdgeFps);
    if (opt->json) {
      nlohmann::json j;
      j["file"] = opt->input;
      j["tempo_bpm"] = track.tempo_bpm;
      j["beat_times_s"] = times;
      j["beat_frames"] = track.beats;
      j["fps"] = audio::kEdgeFps;
      std::cout << j.dump(2) << "\n";
      return;
    }
    std::cout << opt->input << ": tempo " << track.tempo_bpm << " BPM, " << times.size() << " beats\n";
    for (size_t i = 0; i < times.size(); ++i) std::cout << (i ? " " : "") << times[i];
    if (!times.empty()) std::cout << "\n";
  });
}

}  // namespace troupe::cli
