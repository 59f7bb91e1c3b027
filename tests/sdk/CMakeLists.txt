# The SDK end to end: install this build into a scratch prefix, build plugins/examples against
# the *installed* package from a scratch folder, then run the installed `recede` with the
# example plugins (and their conformance suites).
add_test(NAME sdk.examples_against_install
  COMMAND ${CMAKE_COMMAND}
          -DBUILD_DIR=${PROJECT_BINARY_DIR}
          -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/work
          -DGENERATOR=${CMAKE_GENERATOR}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/sdk_test.cmake)
set_tests_properties(sdk.examples_against_install PROPERTIES
  ENVIRONMENT "RECEDE_PLUGIN_PATH=" LABELS sdk TIMEOUT 900)
