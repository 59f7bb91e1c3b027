# docs/config_reference.md stays in sync with the plugins' schemas: regenerated into the build
# tree with the built-in plugins only, then compared with the committed file.
find_program(RECEDE_DOCS_BASH bash REQUIRED)
add_test(NAME docs.config_reference
  COMMAND ${CMAKE_COMMAND} -DBASH=${RECEDE_DOCS_BASH} "-DRECEDE=$<TARGET_FILE:recede>"
          -DSCRIPT=${PROJECT_SOURCE_DIR}/scripts/gen_config_reference.sh
          -DCOMMITTED=${PROJECT_SOURCE_DIR}/docs/config_reference.md
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/config_reference.md
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_config_reference.cmake)
set_tests_properties(docs.config_reference PROPERTIES ENVIRONMENT "RECEDE_PLUGIN_PATH=")
