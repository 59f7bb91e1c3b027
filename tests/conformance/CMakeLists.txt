# Conformance: every plugin the build produces runs its kind's suite. One ctest per kind runs
# `recede conformance --all-builtin --kind K` (it iterates over what `recede plugins` lists, so a
# new plugin is covered without editing a list) and fails on any failure not waived in
# known_failures.txt. Scene plugins that read other formats get their files from the default
# fixtures folder, data/conformance/<plugin>/fixtures.yaml (installed as share/recede/data).
# JUnit: <build>/conformance/<kind>.xml. RUN_SERIAL: the planner checks include time limits
# (10 %), which other tests' CPU load would distort on a 2-core machine.
file(MAKE_DIRECTORY "${PROJECT_BINARY_DIR}/conformance")
foreach(kind IN ITEMS planner controller collision scene simulator)
  add_test(NAME conformance.builtin.${kind}
    COMMAND ${CMAKE_COMMAND} "-DRECEDE=$<TARGET_FILE:recede>" -DKIND=${kind}
            "-DJUNIT=${PROJECT_BINARY_DIR}/conformance/${kind}.xml"
            "-DWAIVERS=${CMAKE_CURRENT_SOURCE_DIR}/known_failures.txt"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/check_conformance.cmake)
  set_tests_properties(conformance.builtin.${kind} PROPERTIES
    ENVIRONMENT "RECEDE_PLUGIN_PATH=" LABELS conformance TIMEOUT 900 RUN_SERIAL TRUE)
endforeach()
# The spheres backend needs a sphere model: run it on the reference Panda (meshes, its SRDF, the
# project's limits.yaml) with its tight cover. The project Panda's 58-sphere cover is too fat for
# the collision cases: its base sphere reaches into the table the base stands on and its covers
# overlap on SRDF-checked pairs, so it reports a collision almost everywhere (docs/spheres.md).
set(_reference_robot "${PROJECT_BINARY_DIR}/conformance/panda_reference")
file(MAKE_DIRECTORY "${_reference_robot}")
configure_file(${PROJECT_SOURCE_DIR}/data/panda_reference/panda.urdf ${_reference_robot}/panda.urdf COPYONLY)
configure_file(${PROJECT_SOURCE_DIR}/data/panda_reference/panda.srdf ${_reference_robot}/panda.srdf COPYONLY)
configure_file(${PROJECT_SOURCE_DIR}/configs/robots/panda/limits.yaml ${_reference_robot}/limits.yaml COPYONLY)
file(CREATE_LINK ${PROJECT_SOURCE_DIR}/data/panda_reference/meshes ${_reference_robot}/meshes SYMBOLIC)
add_test(NAME conformance.spheres
  COMMAND recede conformance spheres --robot "${_reference_robot}"
          --set model=${PROJECT_SOURCE_DIR}/collision/spheres/models/panda_reference_spheres_tight.yaml
          --junit "${PROJECT_BINARY_DIR}/conformance/spheres.xml")
set_tests_properties(conformance.spheres PROPERTIES
  ENVIRONMENT "RECEDE_PLUGIN_PATH=" LABELS conformance TIMEOUT 300 RUN_SERIAL TRUE)
