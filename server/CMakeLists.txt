add_subdirectory(app)
add_subdirectory(vio)
add_subdirectory(runtime)
add_subdirectory(vehicle)
