# Jerk-model MPC: the QP layer (qp/) and the controllers mpc.point_to_point / mpc.tracking.
add_subdirectory(qp)

add_library(recede_mpc_controller STATIC controller/mpc_controller.cpp)
target_include_directories(recede_mpc_controller PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/controller)
target_link_libraries(recede_mpc_controller PUBLIC recede_core PRIVATE recede_qp recede_scurve recede_warnings)
set_target_properties(recede_mpc_controller PROPERTIES POSITION_INDEPENDENT_CODE ON)
recede_add_plugin(NAME mpc SOURCES controller/mpc_plugin.cpp LIBRARIES recede_mpc_controller)

if(RECEDE_BUILD_TESTS)
  add_executable(recede_mpc_controller_test
    controller/test/mpc_test_support.cpp
    controller/test/mpc_controller_test.cpp)
  target_link_libraries(recede_mpc_controller_test PRIVATE recede_mpc_controller GTest::gmock GTest::gtest_main recede_warnings)
  target_compile_definitions(recede_mpc_controller_test PRIVATE RECEDE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(recede_mpc_controller_test DISCOVERY_TIMEOUT 60)

  add_executable(recede_mpc_alloc_test
    controller/test/mpc_test_support.cpp
    controller/test/mpc_alloc_test.cpp)
  target_link_libraries(recede_mpc_alloc_test PRIVATE recede_mpc_controller GTest::gtest_main recede_warnings)
  target_include_directories(recede_mpc_alloc_test PRIVATE "${PROJECT_SOURCE_DIR}/tests/support")
  gtest_discover_tests(recede_mpc_alloc_test DISCOVERY_TIMEOUT 60)

  # The reduced paper experiment (20 pairs instead of 200): every pair converged, no violation.
  add_test(NAME mpc_p2p_experiment_20
           COMMAND recede experiment p2p ${PROJECT_SOURCE_DIR}/configs/experiments/p2p_200.yaml
                   --pairs 20 --out ${CMAKE_CURRENT_BINARY_DIR}/p2p_20)
endif()

if(RECEDE_BUILD_BENCH)
  add_executable(recede_mpc_bench ${PROJECT_SOURCE_DIR}/bench/mpc_bench.cpp
    controller/test/mpc_test_support.cpp)
  target_include_directories(recede_mpc_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/controller/test)
  target_link_libraries(recede_mpc_bench PRIVATE recede_mpc_controller benchmark::benchmark)
endif()
