#pragma once
// The number format the denoiser runs in while sampling. bf16 keeps the weights and the
// denoiser's activations in bfloat16, where this CPU's AVX-512 BF16 GEMMs (oneDNN) are about
// 2x faster than fp32; the DDIM arithmetic, the trajectory write-back and the last step, whose
// x0 is the sample, stay fp32 (TrajectoryDiffusion). Training is fp32 only.
#include <string>

#include "model/tcdiff/denoiser.h"

namespace troupe::diffusion {

enum class Precision { kFp32, kBf16 };

Precision parse_precision(const std::string& name);  // "fp32" | "bf16"; throws Error otherwise
std::string precision_name(Precision precision);

// `model` itself for fp32; for bf16 a copy in eval mode whose floating-point parameters and
// buffers are bfloat16 (integer buffers, e.g. channel indices, stay as they are), so the
// model a trainer or a caller holds is never changed.
tcdiff::Denoiser denoiser_in(const tcdiff::Denoiser& model, Precision precision);

}  // namespace troupe::diffusion
