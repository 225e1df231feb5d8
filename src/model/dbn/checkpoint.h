#pragma once
// Saving and loading a DBN as config + weights through torch::serialize archives. The archive
// functions let a trainer put the model next to its optimizer state and normalizer in one
// checkpoint; the path functions write atomically.
#include <torch/torch.h>

#include <string>

#include "model/dbn/navigator.h"

namespace troupe::dbn {

// Writes "dbn.config.<field>" for every DbnConfig field and "dbn.weights" (a nested archive).
void save_dbn(torch::serialize::OutputArchive& archive, const DanceBeatNavigator& model);
// Rebuilds the model from the stored config and loads its weights. A missing key, an invalid
// config or a weight of the wrong shape throws troupe::Error.
DanceBeatNavigator load_dbn(torch::serialize::InputArchive& archive);

void save_dbn(const std::string& path, const DanceBeatNavigator& model);  // atomic
DanceBeatNavigator load_dbn(const std::string& path);                     // errors name the path

}  // namespace troupe::dbn
