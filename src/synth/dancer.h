#pragma once
// One dancer's full-body motion along a floor path: steps scheduled on the beats and placed on the floor,
// the pelvis over the path with bounce and sway, legs solved onto the footprints, and the upper body
// posed from the style's arm moves. See synth/choreography.h for what a dancer does.
#include "motion/smpl_motion.h"
#include "synth/choreography.h"
#include "synth/floor_path.h"

namespace troupe::synth::choreography {

// The dancer of a validated `spec` along `path`: Z-up SMPL motion, as choreograph_dancer returns it.
motion::SmplMotion dance(const ChoreographySpec& spec, const FloorPath& path);

}  // namespace troupe::synth::choreography
