# collision: fcl — FCL 0.7 backend (library) + its thin plugin module.
add_library(recede_fcl_backend STATIC fcl_backend.cpp convex.cpp)
target_include_directories(recede_fcl_backend PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(recede_fcl_backend PUBLIC recede_core PRIVATE fcl recede_mesh recede_octomap_io
                      recede_warnings)
set_target_properties(recede_fcl_backend PROPERTIES POSITION_INDEPENDENT_CODE ON)

recede_add_plugin(NAME fcl SOURCES fcl_plugin.cpp LIBRARIES recede_fcl_backend)

if(RECEDE_BUILD_TESTS)
  add_executable(recede_fcl_test test/fcl_backend_test.cpp)
  target_link_libraries(recede_fcl_test PRIVATE recede_fcl_backend GTest::gtest_main recede_warnings)
  target_compile_definitions(recede_fcl_test PRIVATE
    RECEDE_DATA_DIR="${PROJECT_SOURCE_DIR}/data" RECEDE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(recede_fcl_test DISCOVERY_TIMEOUT 60)
  add_executable(recede_fcl_alloc_test test/fcl_alloc_test.cpp)
  target_link_libraries(recede_fcl_alloc_test PRIVATE recede_fcl_backend GTest::gtest_main)
  target_include_directories(recede_fcl_alloc_test PRIVATE "${PROJECT_SOURCE_DIR}/tests/support")
  target_compile_definitions(recede_fcl_alloc_test PRIVATE RECEDE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(recede_fcl_alloc_test DISCOVERY_TIMEOUT 60)
  add_executable(recede_convex_test test/convex_test.cpp)
  target_link_libraries(recede_convex_test PRIVATE recede_fcl_backend fcl GTest::gtest_main)
  gtest_discover_tests(recede_convex_test DISCOVERY_TIMEOUT 60)
endif()
