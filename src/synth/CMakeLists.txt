# Troupe-Synth, the licence-free group-dance dataset: songs (music), dancers' motion
# (choreography) and the dataset writer in the AIOZ-GDance layout.
add_library(troupe_synth_music STATIC music.cpp instruments.cpp song_form.cpp song_renderer.cpp style_sounds.cpp
            styles.cpp)
target_link_libraries(troupe_synth_music PUBLIC troupe_core troupe_audio)
troupe_warnings(troupe_synth_music)

# The dancers' motion: per-style choreography along a planned floor path, and human joint limits.
add_library(troupe_synth_dance STATIC choreography.cpp dance_vocabulary.cpp dancer.cpp dancer_body.cpp floor_path.cpp
            joint_limits.cpp phrase_plan.cpp style_vocabularies.cpp)
target_link_libraries(troupe_synth_dance PUBLIC troupe_synth_music troupe_motion)
troupe_use_torch(troupe_synth_dance)
troupe_warnings(troupe_synth_dance)

# The dataset writer (`troupe synth`): songs, formation plans and dancers into the AIOZ layout.
add_library(troupe_synth STATIC dataset.cpp)
target_link_libraries(troupe_synth PUBLIC troupe_synth_dance troupe_control troupe_dataset nlohmann_json::nlohmann_json)
troupe_use_torch(troupe_synth)
troupe_warnings(troupe_synth)
