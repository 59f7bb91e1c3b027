# Google Benchmark targets (speed is measured here, never asserted in unit tests).
add_executable(recede_core_bench core_bench.cpp)
target_link_libraries(recede_core_bench PRIVATE recede_fcl_backend benchmark::benchmark recede_warnings)
target_compile_definitions(recede_core_bench PRIVATE RECEDE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_executable(recede_collision_bench collision_bench.cpp)
target_include_directories(recede_collision_bench SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
target_link_libraries(recede_collision_bench PRIVATE recede_fcl_backend recede_mbm recede_octomap_io
                      octomap octomath benchmark::benchmark recede_warnings)
target_compile_definitions(recede_collision_bench PRIVATE RECEDE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_executable(recede_nn_bench nn_bench.cpp)
target_link_libraries(recede_nn_bench PRIVATE recede_planner_common benchmark::benchmark
                      recede_warnings)
