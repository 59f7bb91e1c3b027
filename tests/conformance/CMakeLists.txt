# Conformance: every plugin the build produces runs its kind's suite. One ctest per kind runs
# `recede conformance --all-builtin --kind K` (it iterates over what `recede plugins` lists, so a
# new plugin is covered without editing a list) and fails on any failure not waived in
# known_failures.txt. Scene plugins that read other formats get their files from fixtures/
# (`--scene-fixtures`: fixtures/<plugin>/fixtures.yaml). JUnit: <build>/conformance/<kind>.xml. RUN_SERIAL: the planner checks
# include time limits (10 %), which other tests' CPU load would distort on a 2-core machine.
file(MAKE_DIRECTORY "${PROJECT_BINARY_DIR}/conformance")
foreach(kind IN ITEMS planner controller collision scene simulator)
  add_test(NAME conformance.builtin.${kind}
    COMMAND ${CMAKE_COMMAND} "-DRECEDE=$<TARGET_FILE:recede>" -DKIND=${kind}
            "-DJUNIT=${PROJECT_BINARY_DIR}/conformance/${kind}.xml"
            "-DWAIVERS=${CMAKE_CURRENT_SOURCE_DIR}/known_failures.txt"
            "-DFIXTURES=${CMAKE_CURRENT_SOURCE_DIR}/fixtures"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/check_conformance.cmake)
  set_tests_properties(conformance.builtin.${kind} PROPERTIES
    ENVIRONMENT "RECEDE_PLUGIN_PATH=" LABELS conformance TIMEOUT 900 RUN_SERIAL TRUE)
endforeach()
# The spheres backend needs a sphere model: run it with the project Panda's.
add_test(NAME conformance.spheres
  COMMAND recede conformance spheres --set model=${PROJECT_SOURCE_DIR}/configs/robots/panda/spheres.yaml
          --junit "${PROJECT_BINARY_DIR}/conformance/spheres.xml")
set_tests_properties(conformance.spheres PROPERTIES
  ENVIRONMENT "RECEDE_PLUGIN_PATH=" LABELS conformance TIMEOUT 300 RUN_SERIAL TRUE)
