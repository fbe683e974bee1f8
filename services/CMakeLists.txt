add_subdirectory(demo)
add_subdirectory(monitor)
add_subdirectory(bench)
