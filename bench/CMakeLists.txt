# Google Benchmark targets (speed is measured here, never asserted in unit tests).
add_executable(recede_core_bench core_bench.cpp)
target_link_libraries(recede_core_bench PRIVATE recede_fcl_backend benchmark::benchmark recede_warnings)
target_compile_definitions(recede_core_bench PRIVATE RECEDE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
