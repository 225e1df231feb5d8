# The viewer: viewer.html (three.js bundled from viewer/web by npm + esbuild at build time and
# embedded here as a string, so build/troupe needs no files at run time) and the floor-plot PNG.
# Torch-free.
find_program(TROUPE_NODE node)
find_program(TROUPE_NPM npm)
if(NOT TROUPE_NODE OR NOT TROUPE_NPM)
  message(FATAL_ERROR "The viewer needs Node.js and npm to bundle three.js at build time: run scripts/setup.sh "
                      "(or apt-get install nodejs npm), or point TROUPE_NODE / TROUPE_NPM at them.")
endif()
find_package(PNG REQUIRED)

set(viewer_web ${PROJECT_SOURCE_DIR}/viewer/web)
set(viewer_out ${PROJECT_BINARY_DIR}/viewer)
file(GLOB viewer_web_sources CONFIGURE_DEPENDS ${viewer_web}/src/*.js)

# node_modules lives in viewer/web (shared by build folders); the stamp records that this build
# folder installed the locked versions, so npm only runs again when the lock file changes.
add_custom_command(
  OUTPUT ${viewer_out}/npm_ci.stamp
  COMMAND ${TROUPE_NPM} ci --no-audit --no-fund --ignore-scripts --loglevel=error
  COMMAND ${CMAKE_COMMAND} -E touch ${viewer_out}/npm_ci.stamp
  WORKING_DIRECTORY ${viewer_web}
  DEPENDS ${viewer_web}/package.json ${viewer_web}/package-lock.json
  COMMENT "npm ci in viewer/web"
  VERBATIM)
add_custom_command(
  OUTPUT ${viewer_out}/viewer_template.html ${viewer_out}/viewer_template.cpp
  COMMAND ${TROUPE_NODE} ${viewer_web}/build.mjs ${viewer_out}
  WORKING_DIRECTORY ${viewer_web}
  DEPENDS ${viewer_out}/npm_ci.stamp ${viewer_web}/build.mjs ${viewer_web}/index.html ${viewer_web_sources}
  COMMENT "Bundling the viewer page (three.js + viewer/web/src)"
  VERBATIM)

add_library(troupe_viewer STATIC
  base64.cpp floor_plot.cpp image.cpp palette.cpp png.cpp viewer_page.cpp ${viewer_out}/viewer_template.cpp)
target_link_libraries(troupe_viewer PUBLIC troupe_core PRIVATE nlohmann_json::nlohmann_json PNG::PNG)
troupe_warnings(troupe_viewer)
