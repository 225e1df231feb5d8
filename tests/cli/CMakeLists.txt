# Runs build/troupe as a user would and checks its exit codes and messages.
troupe_add_gtest(troupe_cli_tests SOURCES cli_test.cpp LIBS troupe_core nlohmann_json::nlohmann_json)
target_compile_definitions(troupe_cli_tests PRIVATE TROUPE_BINARY="$<TARGET_FILE:troupe>")
add_dependencies(troupe_cli_tests troupe)
