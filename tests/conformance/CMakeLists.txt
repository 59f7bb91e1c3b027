# Conformance: every plugin the build produces passes its kind's suite. One ctest runs
# `recede conformance --all-builtin`, which iterates over what `recede plugins` lists, so a new
# plugin is covered without editing a list here. JUnit: <build>/conformance/builtin.xml.
add_test(NAME conformance.all_builtin
  COMMAND recede conformance --all-builtin --junit "${PROJECT_BINARY_DIR}/conformance/builtin.xml")
set_tests_properties(conformance.all_builtin PROPERTIES
  ENVIRONMENT "RECEDE_PLUGIN_PATH=" LABELS conformance TIMEOUT 900)
file(MAKE_DIRECTORY "${PROJECT_BINARY_DIR}/conformance")
