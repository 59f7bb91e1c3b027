# OctoMap scene sources: `octomap` (.bt/.ot files) and `pointcloud_octomap` (PLY/XYZ point cloud ->
# ray-cast octree written to a file). The library recede_octomap_io is also used by the fcl
# backend to load the octree a Scene obstacle names.
find_package(octomap REQUIRED)
add_library(recede_octomap_io STATIC src/octree_io.cpp src/scene_params.cpp)
target_include_directories(recede_octomap_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(recede_octomap_io SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
target_link_libraries(recede_octomap_io PUBLIC recede_core PRIVATE recede_ply octomap octomath recede_warnings)
set_target_properties(recede_octomap_io PROPERTIES POSITION_INDEPENDENT_CODE ON)

recede_add_plugin(NAME octomap SOURCES octomap_plugin.cpp LIBRARIES recede_octomap_io)
recede_add_plugin(NAME pointcloud_octomap SOURCES pointcloud_octomap_plugin.cpp
                  LIBRARIES recede_octomap_io)

if(RECEDE_BUILD_TESTS)
  add_executable(recede_octomap_test test/octomap_test.cpp)
  target_include_directories(recede_octomap_test SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
  target_link_libraries(recede_octomap_test PRIVATE recede_octomap_io recede_fcl_backend octomap
                        octomath GTest::gtest_main recede_warnings)
  target_compile_definitions(recede_octomap_test PRIVATE
    RECEDE_SOURCE_DIR="${PROJECT_SOURCE_DIR}" RECEDE_PLUGIN_DIR="${RECEDE_BUILD_PLUGIN_DIR}")
  add_dependencies(recede_octomap_test recede_plugin_octomap recede_plugin_pointcloud_octomap)
  target_include_directories(recede_octomap_test PRIVATE "${PROJECT_SOURCE_DIR}/tests/support")
  gtest_discover_tests(recede_octomap_test DISCOVERY_TIMEOUT 60)
endif()
