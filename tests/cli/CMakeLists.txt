# Runs build/troupe as a user would and checks its exit codes and messages.
troupe_add_gtest(troupe_cli_tests SOURCES cli_test.cpp LIBS troupe_core nlohmann_json::nlohmann_json)
target_compile_definitions(troupe_cli_tests PRIVATE TROUPE_BINARY="$<TARGET_FILE:troupe>")
add_dependencies(troupe_cli_tests troupe)

# `troupe eval` end to end on a tiny Troupe-Synth dataset; links the motion.npz format to write
# disturbed outputs.
troupe_add_gtest(troupe_eval_cli_tests SOURCES eval_cli_test.cpp LIBS troupe_export troupe_core nlohmann_json::nlohmann_json)
troupe_use_torch(troupe_eval_cli_tests)
target_compile_definitions(troupe_eval_cli_tests PRIVATE TROUPE_BINARY="$<TARGET_FILE:troupe>")
add_dependencies(troupe_eval_cli_tests troupe)

# `troupe edit` on the bundled model: generate -> edit -> edit.
troupe_add_gtest(troupe_edit_cli_tests SOURCES edit_cli_test.cpp LIBS troupe_core nlohmann_json::nlohmann_json)
target_compile_definitions(troupe_edit_cli_tests PRIVATE TROUPE_BINARY="$<TARGET_FILE:troupe>")
add_dependencies(troupe_edit_cli_tests troupe)
