add_executable(recede_core_test config_test.cpp robot_model_test.cpp registry_test.cpp online_test.cpp
  preflight_test.cpp
  bounds_test.cpp core_sections_test.cpp param_binding_test.cpp
  statistics_test.cpp)
target_link_libraries(recede_core_test PRIVATE recede_core GTest::gtest_main recede_warnings)
target_compile_definitions(recede_core_test PRIVATE
  RECEDE_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
  RECEDE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  RECEDE_BUILD_PLUGIN_DIR="${RECEDE_BUILD_PLUGIN_DIR}")
gtest_discover_tests(recede_core_test DISCOVERY_TIMEOUT 60)
