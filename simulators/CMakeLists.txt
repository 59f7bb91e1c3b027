add_subdirectory(kinematic)
