# recede_qp: QP layer of the jerk-model MPC (pure Eigen).
add_library(recede_qp STATIC
  src/foh.cpp
  src/jerk_qp.cpp
  src/admm_qp.cpp
  src/ipm_qp.cpp
  src/qp_io.cpp
)
set_target_properties(recede_qp PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(recede_qp PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(recede_qp PUBLIC Eigen3::Eigen)
if(TARGET recede_warnings)
  target_link_libraries(recede_qp PRIVATE recede_warnings)
endif()

if(RECEDE_BUILD_TESTS)
  include(GoogleTest)
  add_executable(recede_qp_test
    test/test_support.cpp
    test/foh_test.cpp
    test/jerk_qp_test.cpp
    test/admm_qp_test.cpp
    test/ipm_qp_test.cpp
    test/solver_agreement_test.cpp
    test/qp_io_test.cpp
    test/alloc_test.cpp
    test/x_ref_test.cpp
    test/receding_horizon_test.cpp
  )
  target_link_libraries(recede_qp_test PRIVATE recede_qp GTest::gtest GTest::gtest_main)
  target_include_directories(recede_qp_test PRIVATE "${PROJECT_SOURCE_DIR}/tests/support")  # count_new.hpp
  if(TARGET recede_warnings)
    target_link_libraries(recede_qp_test PRIVATE recede_warnings)
  endif()
  gtest_discover_tests(recede_qp_test DISCOVERY_TIMEOUT 60)
endif()

if(RECEDE_BUILD_BENCH)
  add_executable(recede_qp_bench ${PROJECT_SOURCE_DIR}/bench/qp_bench.cpp
    test/test_support.cpp)
  target_include_directories(recede_qp_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/test)
  target_link_libraries(recede_qp_bench PRIVATE recede_qp benchmark::benchmark)
endif()
