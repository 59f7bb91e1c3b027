# Deliberately broken plugins: the conformance suite and the registry must reject each one with
# the specific check or message named below. They are built outside the plugin folder
# (<build>/broken_plugins/<name>/) and never installed, so no normal scan ever sees them.
set(_broken_dir "${PROJECT_BINARY_DIR}/broken_plugins")
set(_expect "${CMAKE_CURRENT_SOURCE_DIR}/expect.sh")

function(_broken_plugin name folder)
  recede_add_plugin(NAME ${name} SOURCES ${ARGN} NO_INSTALL OUTPUT_DIR "${_broken_dir}/${folder}")
endfunction()
_broken_plugin(broken_planners planners broken_planners.cpp)
_broken_plugin(broken_collision collision broken_collision.cpp)
_broken_plugin(broken_abi abi broken_registry.cpp)
_broken_plugin(broken_throw throw broken_registry.cpp)
_broken_plugin(broken_dup_a duplicate broken_registry.cpp)
_broken_plugin(broken_dup_b duplicate broken_registry.cpp)
target_compile_definitions(recede_plugin_broken_abi PRIVATE BROKEN_CASE=1)
target_compile_definitions(recede_plugin_broken_throw PRIVATE BROKEN_CASE=2)
target_compile_definitions(recede_plugin_broken_dup_a PRIVATE BROKEN_CASE=3)
target_compile_definitions(recede_plugin_broken_dup_b PRIVATE BROKEN_CASE=4)
add_custom_target(recede_broken_plugins ALL DEPENDS
  recede_plugin_broken_planners recede_plugin_broken_collision recede_plugin_broken_abi
  recede_plugin_broken_throw recede_plugin_broken_dup_a recede_plugin_broken_dup_b)

set(_recede $<TARGET_FILE:recede>)
set(_planners "${_broken_dir}/planners/librecede_broken_planners.so")
set(_collision "${_broken_dir}/collision/librecede_broken_collision.so")
# name, expected exit code, regexes..., then -- and the command
function(_expect_test name)
  add_test(NAME broken.${name} COMMAND bash ${_expect} ${ARGN})
  set_tests_properties(broken.${name} PROPERTIES ENVIRONMENT "RECEDE_PLUGIN_PATH=" LABELS conformance TIMEOUT 120)
endfunction()

_expect_test(through_obstacle 1 "planner\\.wall +FAIL .*collides" "planner\\.narrow_passage +FAIL .*collides"
  "planner\\.start_in_collision +FAIL"
  -- ${_recede} conformance broken_through_obstacle --plugin-path ${_broken_dir}/planners --filter "planner.*")
_expect_test(hang 1 "planner\\.free +FAIL .*timeout"
  -- ${_recede} conformance broken_hang --plugin-path ${_broken_dir}/planners --filter planner.free --timeout-s 2)
_expect_test(bad_schema 1 "common\\.metadata +FAIL .*step_rad.*default '5' is invalid.*out of range"
  "undocumented': no doc line"
  -- ${_recede} conformance broken_schema --plugin-path ${_broken_dir}/planners --filter "common.*")
_expect_test(missed_collision 1 "collision\\.agree_boxes +FAIL .*missed [0-9]+ collisions"
  "collision\\.agree_shelf +FAIL .*missed"
  -- ${_recede} conformance broken_blind --plugin-path ${_broken_dir}/collision --filter "collision.agree_*")
_expect_test(segfault 1 "collision\\.agree_empty +FAIL .*crashed: SIGSEGV"
  "passed, [1-9][0-9]* failed"
  -- ${_recede} conformance ${_collision} --kind collision --filter "collision.agree_empty")
_expect_test(segfault_survives 1 "common\\.metadata +PASS" "common\\.default_construct +PASS"
  "collision\\.agree_boxes +FAIL .*SIGSEGV" "collision\\.clone +FAIL .*SIGSEGV"
  -- ${_recede} conformance broken_segfault --plugin-path ${_broken_dir}/collision)
_expect_test(abi_mismatch 3 "ABI mismatch" "built against recede ABI [0-9]+"
  -- ${_recede} conformance ${_broken_dir}/abi/librecede_broken_abi.so)
_expect_test(factory_throws 1 "common\\.default_construct +FAIL .*broken_throw.*deliberate failure in the factory"
  -- ${_recede} conformance ${_broken_dir}/throw/librecede_broken_throw.so --filter common.default_construct)
_expect_test(duplicate 3 "duplicate planner plugin 'broken_duplicate'"
  "librecede_broken_dup_a\\.so" "librecede_broken_dup_b\\.so"
  -- ${_recede} plugins --plugin-path ${_broken_dir}/duplicate)
# Usage errors of the runner itself.
_expect_test(usage_no_target 2 "give a plugin library or name" -- ${_recede} conformance)
_expect_test(usage_bad_kind 2 "--kind 'gadget'" -- ${_recede} conformance direct --kind gadget)
_expect_test(not_a_library 3 "not a loadable shared library"
  -- ${_recede} conformance ${CMAKE_CURRENT_SOURCE_DIR}/expect.sh)
_expect_test(no_plugins_in_library 3 "exports no recede plugins"
  -- ${_recede} conformance $<TARGET_FILE:recede_core>)
_expect_test(unknown_name 3 "unknown planner 'dirct'.*did you mean 'direct'" -- ${_recede} conformance dirct)
