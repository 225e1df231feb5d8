# The viewer: C++ unit tests of the page and the floor plot, and the page itself in headless
# Chromium (skipped when Chromium is not installed).
find_package(PNG REQUIRED)
troupe_add_gtest(troupe_viewer_tests SOURCES viewer_page_test.cpp floor_plot_test.cpp
  LIBS troupe_viewer nlohmann_json::nlohmann_json PNG::PNG)

add_executable(troupe_viewer_fixture viewer_fixture.cpp)
target_link_libraries(troupe_viewer_fixture PRIVATE troupe_export troupe_audio)
troupe_use_torch(troupe_viewer_fixture)
troupe_warnings(troupe_viewer_fixture)

add_test(NAME viewer_page_in_chromium
  COMMAND ${TROUPE_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/viewer_page_test.mjs
    --troupe $<TARGET_FILE:troupe> --fixture $<TARGET_FILE:troupe_viewer_fixture>
    --work ${CMAKE_CURRENT_BINARY_DIR}/page_test)
set_tests_properties(viewer_page_in_chromium PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120)
