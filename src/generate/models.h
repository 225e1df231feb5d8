#pragma once
// The two trained networks generation needs, as one model directory (`troupe model pack`):
//
//   DIR/model.json     {"format": "troupe-model", "version": 2, "id": ..., "card": {...}}
//   DIR/dbn.npz        the Dance-Beat Navigator: config, weights, training data description
//   DIR/denoiser.npz   the denoiser: config, the EMA weights of its run, training data description
//
// Packing keeps only what sampling needs from the two training runs (no optimizer state), and
// both files carry the normalizer and feature set of the data they were trained on, which must
// agree. The network files are .npz (model/common/npz_archive.h), read by Troupe's own bounded
// reader: model folders are shared, so they are untrusted input. Version-1 folders (dbn.pt and
// motion.pt, libtorch archives) still load, with a warning; convert_models rewrites them.
#include <nlohmann/json.hpp>

#include <string>

#include "generate/model_description.h"
#include "model/dbn/checkpoint.h"
#include "model/tcdiff/checkpoint.h"

namespace troupe::generate {

struct Models {
  std::string id;
  dbn::TrainedDbn dbn;
  tcdiff::TrainedMotion motion;
  nlohmann::json card = nlohmann::json::object();  // model.json's
  int64_t min_dancers() const;
  int64_t max_dancers() const;
  // The dancer count the denoiser runs on for `dancers` real ones: a paper-fusion denoiser's
  // fixed count (those beyond `dancers` are padding, which it was trained to ignore with
  // `troupe data prepare --pad-to`), otherwise `dancers`.
  int64_t denoiser_dancers(int64_t dancers) const;
  void to(const torch::Device& device);  // both networks
};

// Throws Error naming the directory or file: missing files, another format version, or two
// networks trained on different features or windows.
Models load_models(const std::string& dir);

// Writes a model directory from a trained DBN and denoiser (`troupe model pack` reads them from
// the checkpoints of a `troupe train dbn` and a `troupe train motion` run). model.json's card
// holds `card` plus what the networks record: feature set, window, each one's config and steps.
void pack_models(const dbn::TrainedDbn& dbn, const tcdiff::TrainedMotion& motion, const std::string& out_dir,
                 const std::string& id, const nlohmann::json& card);

// Loads the model folder `in_dir` (either version) and packs it again into `out_dir`, as the
// current version, with the same id and card (`troupe model convert`).
void convert_models(const std::string& in_dir, const std::string& out_dir);

// The bundled model shipped in the repository (models/ beside the binary's source tree), or
// the directory in $TROUPE_MODEL when set.
std::string default_model_dir();

}  // namespace troupe::generate
