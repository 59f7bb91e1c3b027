# collision: cascade — a conservative fast backend first, an exact one where it reports a
# collision (both other collision plugins, made by name through the Context).
add_library(recede_cascade_backend STATIC cascade_checker.cpp)
target_include_directories(recede_cascade_backend PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(recede_cascade_backend PUBLIC recede_core PRIVATE recede_warnings)
set_target_properties(recede_cascade_backend PROPERTIES POSITION_INDEPENDENT_CODE ON)

recede_add_plugin(NAME cascade SOURCES cascade_plugin.cpp LIBRARIES recede_cascade_backend)

if(RECEDE_BUILD_TESTS)
  add_executable(recede_cascade_test test/cascade_test.cpp)
  target_link_libraries(recede_cascade_test PRIVATE recede_planner_test_support recede_mbm
                        GTest::gtest_main recede_warnings)
  target_compile_definitions(recede_cascade_test PRIVATE
    RECEDE_DATA_DIR="${PROJECT_SOURCE_DIR}/data" RECEDE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(recede_cascade_test recede_plugin_cascade recede_plugin_spheres
                   recede_plugin_fcl)
  gtest_discover_tests(recede_cascade_test DISCOVERY_TIMEOUT 60)
  # The conformance suite with a sphere model for the fast backend (the --all-builtin run skips
  # cascade: fast_params is required). The project Panda's spheres cover its primitives
  # (SpheresAgreement.ProjectPandaVsFclPrimitives), so every collision case must agree with fcl.
  add_test(NAME conformance.cascade
    COMMAND recede conformance cascade
            "--set" "fast_params={model: ${PROJECT_SOURCE_DIR}/configs/robots/panda/spheres.yaml}"
            --junit "${PROJECT_BINARY_DIR}/conformance/cascade.xml")
  set_tests_properties(conformance.cascade PROPERTIES
    ENVIRONMENT "RECEDE_PLUGIN_PATH=" LABELS conformance TIMEOUT 300 RUN_SERIAL TRUE)
endif()
