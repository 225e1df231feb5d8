# Formations, formation plans, the slot assignment and the collision-free path planner (torch-free).
add_library(troupe_control STATIC assignment.cpp formation.cpp move.cpp path_planner.cpp plan.cpp)
target_link_libraries(troupe_control PUBLIC troupe_core PRIVATE nlohmann_json::nlohmann_json)
troupe_warnings(troupe_control)
