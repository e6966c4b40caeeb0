add_subdirectory(common)
add_subdirectory(demo)
add_subdirectory(launch)
add_subdirectory(cli)
