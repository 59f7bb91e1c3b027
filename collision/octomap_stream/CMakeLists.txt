# Scene source `pointcloud_stream`: time-stamped point clouds inserted incrementally into an OctoMap
# octree during a run (recede/scene_stream.hpp; moving-obstacle scenario (c), docs/online.md).
find_package(octomap REQUIRED)
recede_add_plugin(NAME pointcloud_stream SOURCES pointcloud_stream_plugin.cpp
                  LIBRARIES recede_octomap_io octomap octomath)
target_include_directories(recede_plugin_pointcloud_stream SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})

if(RECEDE_BUILD_TESTS)
  add_executable(recede_pointcloud_stream_test test/pointcloud_stream_test.cpp)
  target_link_libraries(recede_pointcloud_stream_test PRIVATE recede_octomap_io GTest::gtest_main
                        recede_warnings)
  target_compile_definitions(recede_pointcloud_stream_test PRIVATE
    RECEDE_PLUGIN_DIR="${RECEDE_BUILD_PLUGIN_DIR}")
  add_dependencies(recede_pointcloud_stream_test recede_plugin_pointcloud_stream)
  target_include_directories(recede_pointcloud_stream_test PRIVATE "${PROJECT_SOURCE_DIR}/tests/support")
  gtest_discover_tests(recede_pointcloud_stream_test DISCOVERY_TIMEOUT 60)
endif()
