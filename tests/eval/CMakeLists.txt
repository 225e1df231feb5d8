troupe_add_gtest(troupe_eval_tests
  SOURCES features_test.cpp frechet_test.cpp beat_alignment_test.cpp pfc_test.cpp group_test.cpp tif_test.cpp
          mesh_tif_test.cpp spacing_test.cpp evaluate_test.cpp
  LIBS troupe_eval)
troupe_use_torch(troupe_eval_tests)

# eval/clips.h and eval/clip_report.h on a small Troupe-Synth dataset, its cache and output folders.
troupe_add_gtest(troupe_eval_clips_tests SOURCES clips_test.cpp LIBS troupe_eval_clips troupe_synth)
troupe_use_torch(troupe_eval_clips_tests)
