add_subdirectory(mesh)
add_subdirectory(fcl)
add_subdirectory(scene_file)
add_subdirectory(spheres)
