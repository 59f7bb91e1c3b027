# MotionBenchMaker problems: the problem reader (recede_mbm, also for benchmark runners) and the
# `mbm` scene plugin.
add_library(recede_mbm STATIC src/problem.cpp)
target_include_directories(recede_mbm PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(recede_mbm PUBLIC recede_core PRIVATE recede_warnings)
set_target_properties(recede_mbm PROPERTIES POSITION_INDEPENDENT_CODE ON)

recede_add_plugin(NAME mbm SOURCES mbm_plugin.cpp LIBRARIES recede_mbm)

if(RECEDE_BUILD_TESTS)
  add_executable(recede_mbm_test test/mbm_test.cpp)
  target_link_libraries(recede_mbm_test PRIVATE recede_mbm recede_fcl_backend GTest::gtest_main
                        recede_warnings)
  target_compile_definitions(recede_mbm_test PRIVATE
    RECEDE_DATA_DIR="${PROJECT_SOURCE_DIR}/data" RECEDE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(recede_mbm_test DISCOVERY_TIMEOUT 60)
endif()
