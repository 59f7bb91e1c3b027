add_subdirectory(scurve)
if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/mpc/CMakeLists.txt")
  add_subdirectory(mpc)
endif()
