# The repository stands on its own: no tracked file names a path outside it.
find_program(RECEDE_REPO_PYTHON python3 REQUIRED)
add_test(NAME repo.no_outside_paths
  COMMAND ${RECEDE_REPO_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_paths.py ${PROJECT_SOURCE_DIR})

# A packager's configuration: the library, CLI and plugins without the tests and the benchmarks.
add_test(NAME repo.configure_without_tests_and_bench
  COMMAND ${CMAKE_COMMAND} -S ${PROJECT_SOURCE_DIR} -B ${CMAKE_CURRENT_BINARY_DIR}/no_tests_no_bench
          -G "${CMAKE_GENERATOR}" -DRECEDE_BUILD_TESTS=OFF -DRECEDE_BUILD_BENCH=OFF)
