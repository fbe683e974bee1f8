add_subdirectory(telemetry)
add_subdirectory(transport)
add_subdirectory(app)
add_subdirectory(monitor)
