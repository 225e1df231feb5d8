#pragma once
// The movement vocabularies of the five Troupe-Synth styles (synth/styles.h), written out move by move.
#include "synth/dance_vocabulary.h"
#include "synth/styles.h"

namespace troupe::synth::choreography {

// The style's vocabulary, built once. Throws troupe::Error for a value outside the enum.
const StyleVocabulary& vocabulary(Style style);

}  // namespace troupe::synth::choreography
