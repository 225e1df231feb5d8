# One library per concept; the CLI links them into build/troupe.
add_subdirectory(core)
add_subdirectory(data)
add_subdirectory(audio)
add_subdirectory(motion)
add_subdirectory(eval)
add_subdirectory(model)
add_subdirectory(diffusion)
add_subdirectory(cli)
