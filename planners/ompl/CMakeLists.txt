# planner: ompl.<Name> — OMPL 1.5 geometric planners, one library, one descriptor per planner.
# Debian's OMPL config gives variables only and names an uninstalled libboost_serialization.so:
# wrap only libompl.so in an imported target.
find_package(ompl 1.5 REQUIRED)
if(NOT TARGET recede_ompl_imported)
  find_library(RECEDE_OMPL_LIBRARY NAMES ompl PATHS ${OMPL_LIBRARY_DIR} NO_DEFAULT_PATH REQUIRED)
  add_library(recede_ompl_imported UNKNOWN IMPORTED)
  set_target_properties(recede_ompl_imported PROPERTIES
    IMPORTED_LOCATION "${RECEDE_OMPL_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${OMPL_INCLUDE_DIR}")
  target_link_libraries(recede_ompl_imported INTERFACE Eigen3::Eigen Boost::headers)
endif()

recede_add_plugin(NAME ompl SOURCES ompl_planners.cpp
                  LIBRARIES recede_planner_common recede_ompl_imported)

if(RECEDE_BUILD_TESTS)
  add_executable(ompl_planners_test test/ompl_planners_test.cpp)
  target_link_libraries(ompl_planners_test PRIVATE recede_planner_test_support GTest::gtest_main
                        recede_warnings)
  add_dependencies(ompl_planners_test recede_plugin_ompl recede_plugin_fcl)
  gtest_discover_tests(ompl_planners_test)
endif()
