# One library per concept; the CLI links them into build/troupe.
add_subdirectory(core)
add_subdirectory(motion)
add_subdirectory(cli)
