#pragma once
// Hand count of the floating-point work of one denoiser forward pass (one guidance branch, one
// sample): 2 FLOPs per multiply-add of every matrix product; normalizations, softmax and
// element-wise ops are left out (they are a few percent). docs/tcdiff.md derives it term by term.
#include <cstdint>
#include <map>
#include <string>

#include "model/tcdiff/config.h"

namespace troupe::tcdiff {

// FLOPs per part of the model for C dancers and the config's window.
std::map<std::string, double> denoiser_forward_flops(const TcdiffConfig& config, int64_t dancers);

}  // namespace troupe::tcdiff
