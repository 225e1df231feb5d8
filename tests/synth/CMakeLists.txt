add_subdirectory(music)
add_subdirectory(dance)
add_subdirectory(dataset)
