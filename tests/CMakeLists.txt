# Cross-cutting tests: the CLI end to end, bad inputs with expected exit codes and messages.
set(RECEDE_CLI "$<TARGET_FILE:recede>")

# End to end: the default pipeline succeeds and its metrics say so.
add_test(NAME cli.default_pipeline
  COMMAND ${CMAKE_COMMAND} -DRECEDE=${RECEDE_CLI} -DCONFIG=${PROJECT_SOURCE_DIR}/configs/default.yaml
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/out_default -P ${CMAKE_CURRENT_SOURCE_DIR}/integration/run_and_check.cmake)

# Moving obstacles: a box slides into the path / crosses it back and forth / appears in
# an OctoMap stream (pointcloud_stream); the runs must reach the goal and the validator
# (time-varying scene) must find no collision.
foreach(sc IN ITEMS slide cross octomap)
  add_test(NAME cli.dynamic_${sc}
    COMMAND ${CMAKE_COMMAND} -DRECEDE=${RECEDE_CLI}
            -DCONFIG=${PROJECT_SOURCE_DIR}/configs/experiments/dynamic_${sc}.yaml
            -DOUT=${CMAKE_CURRENT_BINARY_DIR}/out_dynamic_${sc} -P ${CMAKE_CURRENT_SOURCE_DIR}/integration/run_and_check.cmake)
endforeach()

# `recede self-collision`: the project Panda's fraction of self-colliding uniform samples and
# its link pairs (link5 / link7 the most frequent: configs/robots/panda/README.md).
add_test(NAME cli.self_collision
  COMMAND ${CMAKE_COMMAND} "-DRECEDE=$<TARGET_FILE:recede>"
          "-DARGS=self-collision ${PROJECT_SOURCE_DIR}/configs/default.yaml --samples 2000 --seed 3"
          -DEXIT=0
          "-DREGEX=self-collision: [1-9][0-9]* / 2000 uniform configurations within the position limits collide \\([0-9.]+ %\\).*seed 3\ncolliding link pairs[^\n]*\n  panda_link5 / panda_link7: [0-9]+"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/bad_inputs/check_cli.cmake)

# `recede schema`: the core sections listed, and one section's keys in the format of `plugins NAME`.
add_test(NAME cli.schema.list
  COMMAND ${CMAKE_COMMAND} "-DRECEDE=$<TARGET_FILE:recede>" -DARGS=schema -DEXIT=0
          "-DREGEX=^top +the config's top level[^\n]*\nrobot +[^\n]*\ntask +[^\n]*\nplanner +[^\n]*\nexecution +[^\n]*\nvalidation +[^\n]*\nonline +[^\n]*\n7 core sections"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/bad_inputs/check_cli.cmake)
add_test(NAME cli.schema.section
  COMMAND ${CMAKE_COMMAND} "-DRECEDE=$<TARGET_FILE:recede>" "-DARGS=schema execution" -DEXIT=0
          "-DREGEX=^section 'execution' [^\n]*\n  keys:\n    control_period_s +real +default 0\\.001 +unit s +range \\[1e-05, 1\\] +controller and simulator step.*\n    preflight_replans +int +default 2 +unit - +range \\[0, 100\\] "
          -P ${CMAKE_CURRENT_SOURCE_DIR}/bad_inputs/check_cli.cmake)
add_test(NAME cli.schema.markdown
  COMMAND ${CMAKE_COMMAND} "-DRECEDE=$<TARGET_FILE:recede>" "-DARGS=schema online --markdown"
          -DEXIT=0
          "-DREGEX=^\\| parameter \\| type \\| default \\| unit \\|.*\n\\| `stop_policy` \\| choice \\| `brake` \\|"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/bad_inputs/check_cli.cmake)

# Every shipped config validates (configs/ is the user-facing surface: keep it loadable).
file(GLOB_RECURSE RECEDE_SHIPPED_CONFIGS CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/configs/*.yaml")
foreach(cfg IN LISTS RECEDE_SHIPPED_CONFIGS)
  file(READ "${cfg}" head LIMIT 400)
  if(head MATCHES "(^|\n)task:" OR head MATCHES "(^|\n)extends:")
    file(RELATIVE_PATH rel "${PROJECT_SOURCE_DIR}/configs" "${cfg}")
    add_test(NAME cli.validate.${rel} COMMAND recede validate "${cfg}")
  endif()
endforeach()

# Bad inputs: each case is a config (or CLI arguments) with the exit code and a message regex.
include(${CMAKE_CURRENT_SOURCE_DIR}/bad_inputs/cases.cmake)
foreach(part IN ITEMS model bounds outputs plugins)
  include(${CMAKE_CURRENT_SOURCE_DIR}/bad_inputs/cases_${part}.cmake)
endforeach()

foreach(dir IN ITEMS conformance broken_plugins sdk bench repo docs)
  add_subdirectory(${dir})
endforeach()
