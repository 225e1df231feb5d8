#pragma once
// Access to the librosa 0.9.2 golden set (shared/audio_golden_librosa092) and comparison
// helpers that report where the largest deviation is.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "audio/decode.h"
#include "audio/matrix.h"
#include "core/npy.h"

namespace troupe::audio::testing {

// The five golden signals; "silence" lacks the arrays that would be trivial.
inline const std::vector<std::string> kSignals = {"click120", "a440", "cmaj", "mix", "silence"};
inline const std::vector<std::string> kSoundingSignals = {"click120", "a440", "cmaj", "mix"};

std::string golden_dir();
const nlohmann::json& manifest();
// manifest()["signals"][signal][recipe], recipe "edge" or "tcdiff".
const nlohmann::json& golden_info(const std::string& signal, const std::string& recipe);
Audio golden_wav(const std::string& signal);
// `<signal>__<name>.npy`, values in C order.
NpyArray golden_array(const std::string& signal, const std::string& name);

// max |a - b| with its index; fails if sizes differ.
::testing::AssertionResult near_abs(const std::vector<double>& actual, const std::vector<double>& expected, double tol);
// |a - b| <= tol·|b| + floor per element.
::testing::AssertionResult near_rel(const std::vector<double>& actual, const std::vector<double>& expected, double tol,
                                    double floor);

std::vector<double> to_doubles(const std::vector<float>& v);
std::vector<size_t> to_frames(const nlohmann::json& list);

}  // namespace troupe::audio::testing
