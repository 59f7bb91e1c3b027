add_subdirectory(scurve)
add_subdirectory(mpc)
add_subdirectory(convex_regions)
