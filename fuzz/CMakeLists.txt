# libFuzzer targets for recede's readers of untrusted files (RECEDE_FUZZ=ON, clang; docs/testing.md).
# Every library is already built with -fsanitize=fuzzer-no-link,address,undefined
# (cmake/Sanitize.cmake); the targets add libFuzzer's main. `recede_fuzzers` builds them all.
find_package(console_bridge REQUIRED)
add_custom_target(recede_fuzzers)

function(recede_add_fuzzer name)
  add_executable(${name}_fuzz ${name}_fuzz.cpp)
  target_link_libraries(${name}_fuzz PRIVATE recede_core ${ARGN} recede_warnings)
  target_link_options(${name}_fuzz PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(${name}_fuzz PRIVATE
    RECEDE_FUZZ_ROBOT_DIR="${PROJECT_SOURCE_DIR}/configs/robots/panda")
  set_target_properties(${name}_fuzz PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/fuzz")
  add_dependencies(recede_fuzzers ${name}_fuzz)
endfunction()

recede_add_fuzzer(config)
recede_add_fuzzer(config_roundtrip)
recede_add_fuzzer(urdf console_bridge::console_bridge)
recede_add_fuzzer(srdf)
recede_add_fuzzer(scene)
recede_add_fuzzer(mbm recede_mbm)
recede_add_fuzzer(octree recede_octomap_io)
recede_add_fuzzer(pointcloud recede_octomap_io)
recede_add_fuzzer(trajectory)
