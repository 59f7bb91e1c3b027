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
_broken_plugin(broken_old_abi old_abi broken_registry.cpp)
_broken_plugin(broken_throw throw broken_registry.cpp)
_broken_plugin(broken_dup_a duplicate broken_registry.cpp)
_broken_plugin(broken_dup_b duplicate broken_registry.cpp)
_broken_plugin(broken_stale unloadable broken_load.cpp)
_broken_plugin(broken_ctor ctor broken_load.cpp)
target_compile_definitions(recede_plugin_broken_abi PRIVATE BROKEN_CASE=1)
target_compile_definitions(recede_plugin_broken_old_abi PRIVATE BROKEN_CASE=5)
target_compile_definitions(recede_plugin_broken_throw PRIVATE BROKEN_CASE=2)
target_compile_definitions(recede_plugin_broken_dup_a PRIVATE BROKEN_CASE=3)
target_compile_definitions(recede_plugin_broken_dup_b PRIVATE BROKEN_CASE=4)
target_compile_definitions(recede_plugin_broken_stale PRIVATE BROKEN_CASE=1)
target_compile_definitions(recede_plugin_broken_ctor PRIVATE BROKEN_CASE=2)
# Beside the stale library: a file named like a library that is not one.
file(WRITE "${_broken_dir}/unloadable/libgarbage.so" "not a shared library\n")
add_custom_target(recede_broken_plugins ALL DEPENDS
  recede_plugin_broken_planners recede_plugin_broken_collision recede_plugin_broken_abi
  recede_plugin_broken_old_abi
  recede_plugin_broken_throw recede_plugin_broken_dup_a recede_plugin_broken_dup_b
  recede_plugin_broken_stale recede_plugin_broken_ctor)

set(_recede $<TARGET_FILE:recede>)
set(_planners "${_broken_dir}/planners/librecede_broken_planners.so")
set(_collision "${_broken_dir}/collision/librecede_broken_collision.so")
# name, expected exit code, regexes..., then -- and the command
function(_expect_test name)
  add_test(NAME broken.${name} COMMAND bash ${_expect} ${ARGN})
  set_tests_properties(broken.${name} PROPERTIES ENVIRONMENT "RECEDE_PLUGIN_PATH=" LABELS conformance TIMEOUT 120)
endfunction()
# The same with RECEDE_PLUGIN_PATH set to a folder of broken plugins.
function(_expect_test_in folder name)
  add_test(NAME broken.${name} COMMAND bash ${_expect} ${ARGN})
  set_tests_properties(broken.${name} PROPERTIES
    ENVIRONMENT "RECEDE_PLUGIN_PATH=${_broken_dir}/${folder};RECEDE_NO_ISOLATION="
    LABELS conformance TIMEOUT 120)
endfunction()
set(_show bash ${CMAKE_CURRENT_SOURCE_DIR}/run_show.sh)
set(_work "${CMAKE_CURRENT_BINARY_DIR}")
set(_direct "${PROJECT_SOURCE_DIR}/configs/direct_scurve.yaml")

_expect_test(through_obstacle 1 "planner\\.wall +FAIL .*collides" "planner\\.narrow_passage +FAIL .*collides"
  "planner\\.start_in_collision +FAIL"
  -- ${_recede} conformance broken_through_obstacle --plugin-path ${_broken_dir}/planners --filter "planner.*")
_expect_test(hang 1 "planner\\.free +FAIL .*timeout"
  -- ${_recede} conformance broken_hang --plugin-path ${_broken_dir}/planners --filter planner.free --timeout-s 2)
_expect_test(bad_schema 1 "common\\.metadata +FAIL .*step_rad.*default '5' is invalid.*out of range"
  "mode.*default 'fast' is invalid.*not one of" "undocumented': no doc line"
  "common\\.default_construct +FAIL .*schema is defective"
  -- ${_recede} conformance broken_schema --plugin-path ${_broken_dir}/planners --filter "common.*")
# A schema defect is the plugin's error (exit 3), wherever the schema is read.
_expect_test(schema_defect_listing 3 "SCHEMA DEFECT: parameter 'step_rad': default '5'"
  "SCHEMA DEFECT: parameter 'mode': default 'fast'" "plugin 'broken_schema'.*schema is defective"
  -- ${_recede} plugins broken_schema --plugin-path ${_broken_dir}/planners)
_expect_test_in(planners schema_defect_validate 3
  "plugin 'broken_schema'.*librecede_broken_planners\\.so.*schema is defective.*step_rad"
  "!<default of"
  -- ${_recede} validate ${_direct} --set planner.plugin=broken_schema --set "planner.params={}")
# A checker that answers "collision" everywhere is not conservative but useless.
_expect_test(always_colliding 1
  "collision\\.agree_empty +FAIL .*reports a collision at [0-9]+ of [0-9]+ configurations that fcl finds free by > 5 cm"
  "collision\\.agree_boxes +FAIL .*reports a collision" "collision\\.agree_shelf +FAIL .*reports a collision"
  -- ${_recede} conformance broken_always --plugin-path ${_broken_dir}/collision --filter "collision.agree_*")
# --filter 'planner.*' selects the planner cases, not the common ones.
_expect_test(filter_exact 0 "planner\\.free" "planner\\.determinism" "!common\\."
  -- ${_recede} conformance direct --filter "planner.*" --list)
_expect_test(filter_qualified 0 "common\\.metadata" "!planner\\.free"
  -- ${_recede} conformance direct --filter "planner.direct/common.*" --list)
# A JUnit file for every outcome: a library that fails to load, an unknown name.
_expect_test(junit_load_failure 3 "ABI mismatch" "<testcase [^>]*name=\"load\".*<failure message=\"[^\"]*ABI mismatch"
  -- ${_show} ${_work}/abi.xml -- ${_recede} conformance ${_broken_dir}/abi/librecede_broken_abi.so --junit ${_work}/abi.xml)
_expect_test(junit_unknown_name 3 "<failure message=\"[^\"]*unknown planner 'dirct'"
  -- ${_show} ${_work}/unknown.xml -- ${_recede} conformance dirct --junit ${_work}/unknown.xml)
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
# A plugin built against the previous ABI (3, capabilities as text): refused with both versions
# named, before anything of it runs; on the search path it is skipped and listed.
_expect_test(old_abi 3
  "ABI mismatch: the plugin was built against recede ABI 3, this core has ABI 4. rebuild the plugin against this SDK"
  -- ${_recede} conformance ${_broken_dir}/old_abi/librecede_broken_old_abi.so)
_expect_test_in(old_abi old_abi_listed 0
  "BROKEN [^ ]*librecede_broken_old_abi\\.so: plugin 'broken_old_abi': ABI mismatch: the plugin was built against recede ABI 3"
  "planner +direct "
  -- ${_recede} plugins)
_expect_test(factory_throws 1 "common\\.default_construct +FAIL .*broken_throw.*deliberate failure in the factory"
  -- ${_recede} conformance ${_broken_dir}/throw/librecede_broken_throw.so --filter common.default_construct)
# Two libraries with the same kind and name: the first in the search order (file names sorted
# within a folder) wins, with a note naming both.
_expect_test(duplicate 0 "broken_duplicate +0\\.0\\.1 +[^ ]*librecede_broken_dup_a\\.so"
  "note: planner plugin 'broken_duplicate' of [^ ]*librecede_broken_dup_b\\.so is ignored: [^ ]*librecede_broken_dup_a\\.so provides it and comes first"
  -- ${_recede} plugins --plugin-path ${_broken_dir}/duplicate)
# Unloadable libraries on the search path (a stale build, a file that is no library) are skipped
# with a warning and listed; commands that do not need them work.
_expect_test_in(unloadable unloadable_listed 0 "BROKEN [^ ]*librecede_broken_stale\\.so: failed to load: .*undefined symbol"
  "BROKEN [^ ]*libgarbage\\.so: not a loadable shared library" "planner +direct "
  "warning: skipped plugin library [^ ]*librecede_broken_stale\\.so"
  -- ${_recede} plugins)
_expect_test_in(unloadable unloadable_validate 0 "default\\.yaml: valid"
  -- ${_recede} validate ${PROJECT_SOURCE_DIR}/configs/default.yaml)
_expect_test_in(unloadable unloadable_run 0 "success: goal reached"
  -- ${_recede} run ${_direct} --out ${_work}/unloadable_run --quiet)
_expect_test_in(unloadable unloadable_lookup 3
  "unknown planner 'broken_stale'.*probably in a plugin library that was skipped: [^ ]*librecede_broken_stale\\.so \\(failed to load"
  -- ${_recede} validate ${_direct} --set planner.plugin=broken_stale)
# `recede run` survives a plugin that crashes or hangs: exit 5, metrics.json says why.
_expect_test_in(planners run_crash 5 "FAILED: a plugin crashed in planner 'broken_crash' plan\\(\\): SIGSEGV"
  "\"success\": false" "\"message\": \"a plugin crashed in planner 'broken_crash' plan\\(\\): SIGSEGV" "\"exit_code\": 5"
  -- ${_show} ${_work}/run_crash/metrics.json -- ${_recede} run ${_direct} --set planner.plugin=broken_crash
     --set "planner.params={}" --out ${_work}/run_crash --quiet)
_expect_test_in(planners run_hang 5 "stopped at the time limit: planner 'broken_hang' plan\\(\\) did not return within its time limit 1 s \\+ 1 s grace"
  "\"success\": false" "\"message\": \"stopped at the time limit: planner 'broken_hang'" "\"exit_code\": 5"
  -- ${_show} ${_work}/run_hang/metrics.json -- ${_recede} run ${_direct} --set planner.plugin=broken_hang
     --set "planner.params={}" --set planner.time_limit_s=1 --out ${_work}/run_hang --quiet)
# Without isolation the crash takes the process down (the reason isolation is the default).
_expect_test_in(planners run_crash_no_isolation 139 ""
  -- ${_recede} run ${_direct} --set planner.plugin=broken_crash --set "planner.params={}"
     --out ${_work}/run_crash_inproc --quiet --no-isolation)
# The trust boundary: plugin_paths in a config, and report on a results folder.
add_test(NAME broken.trust_config_plugin_paths
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/trust.sh ${_recede} ${_broken_dir}/ctor ${_work}/trust ${_direct})
set_tests_properties(broken.trust_config_plugin_paths PROPERTIES
  ENVIRONMENT "RECEDE_PLUGIN_PATH=;RECEDE_ALLOW_CONFIG_PLUGIN_PATHS=" LABELS conformance TIMEOUT 300)
# Usage errors of the runner itself.
_expect_test(usage_no_target 2 "give a plugin library or name" -- ${_recede} conformance)
_expect_test(usage_bad_kind 2 "--kind 'gadget'" -- ${_recede} conformance direct --kind gadget)
_expect_test(not_a_library 3 "not a loadable shared library"
  -- ${_recede} conformance ${CMAKE_CURRENT_SOURCE_DIR}/expect.sh)
_expect_test(no_plugins_in_library 3 "exports no recede plugins"
  -- ${_recede} conformance $<TARGET_FILE:recede_core>)
_expect_test(unknown_name 3 "unknown planner 'dirct'.*did you mean 'direct'" -- ${_recede} conformance dirct)
