# The repository stands on its own: no tracked file names a path outside it.
find_program(RECEDE_REPO_PYTHON python3 REQUIRED)
add_test(NAME repo.no_outside_paths
  COMMAND ${RECEDE_REPO_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_paths.py ${PROJECT_SOURCE_DIR})
