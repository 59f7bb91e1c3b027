# simulator: simbody. simbody_backend.cpp is the only file that includes <Simbody.h>; it builds as
# C++17 (Simbody 3.7 headers do not compile as C++20 with GCC 12), everything else as C++20.
find_package(Simbody QUIET)
if(NOT Simbody_FOUND)
  message(STATUS "recede: Simbody not found, skipping simulators/simbody")
  return()
endif()

add_library(recede_simbody_backend STATIC simbody_backend.cpp)
set_target_properties(recede_simbody_backend PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON
                                                        POSITION_INDEPENDENT_CODE ON)
target_include_directories(recede_simbody_backend PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(recede_simbody_backend PUBLIC Eigen3::Eigen
                      PRIVATE SimTKsimbody SimTKmath SimTKcommon recede_warnings)

add_library(recede_simbody_sim STATIC simbody_simulator.cpp simbody_params.cpp)
target_include_directories(recede_simbody_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(recede_simbody_sim PUBLIC recede_core PRIVATE recede_simbody_backend recede_warnings)
set_target_properties(recede_simbody_sim PROPERTIES POSITION_INDEPENDENT_CODE ON)
recede_add_plugin(NAME simbody SOURCES simbody_plugin.cpp LIBRARIES recede_simbody_sim)

if(RECEDE_BUILD_TESTS)
  add_executable(recede_simbody_test test/simbody_simulator_test.cpp)
  target_link_libraries(recede_simbody_test PRIVATE recede_simbody_sim recede_scurve GTest::gtest_main
                        recede_warnings)
  target_compile_definitions(recede_simbody_test PRIVATE RECEDE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(recede_simbody_test)
endif()

if(RECEDE_BUILD_BENCH)
  add_executable(recede_simbody_bench ${PROJECT_SOURCE_DIR}/bench/simbody_bench.cpp)
  target_link_libraries(recede_simbody_bench PRIVATE recede_simbody_sim benchmark::benchmark recede_warnings)
  target_compile_definitions(recede_simbody_bench PRIVATE RECEDE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
