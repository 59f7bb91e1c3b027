# Bad inputs: plugins (recede_bad_input is defined in cases.cmake).
# A config that names plugin folders needs the user's opt-in: a config is code.
recede_bad_input(plugin_paths_without_opt_in 2 "key 'plugin_paths'.*--allow-config-plugin-paths.*RECEDE_ALLOW_CONFIG_PLUGIN_PATHS=1" validate ${DEFAULT} "--set" "plugin_paths=[${BAD}]")
recede_bad_input(plugin_paths_run_without_opt_in 2 "key 'plugin_paths'.*--allow-config-plugin-paths" run ${DEFAULT} "--set" "plugin_paths=[${BAD}]" --out ${CMAKE_CURRENT_BINARY_DIR}/bad_plugin_paths --quiet)
recede_bad_input(plugin_paths_with_opt_in 0 "valid" validate ${DEFAULT} "--set" "plugin_paths=[${BAD}]" --allow-config-plugin-paths)
recede_bad_input(plugin_paths_other_command 2 "plugin folder .*comes from a config's 'plugin_paths'.*--allow-config-plugin-paths" self-collision ${DEFAULT} "--set" "plugin_paths=[${BAD}]" --samples 10)
# pointcloud_octomap writes only under the run's output folder, or where the user allowed it.
set(OCTOCLOUD ${PROJECT_SOURCE_DIR}/configs/scenes/octomap_pointcloud.yaml)
recede_bad_input(octomap_output_absolute 2 "key 'scene\\.params\\.output'.*is an absolute path.*--allow-absolute-output" validate ${OCTOCLOUD} --set scene.params.output=${CMAKE_CURRENT_BINARY_DIR}/escape.bt)
recede_bad_input(octomap_output_parent 2 "key 'scene\\.params\\.output'.*leads out of the run's output folder" validate ${OCTOCLOUD} --set scene.params.output=../../escape.bt)
recede_bad_input(octomap_output_run_parent 2 "key 'scene\\.params\\.output'.*leads out of the run's output folder" run ${OCTOCLOUD} --set scene.params.output=sub/../../escape.bt --out ${CMAKE_CURRENT_BINARY_DIR}/bad_octo_out --quiet)
recede_bad_input(octomap_output_relative 0 "success: goal reached" run ${OCTOCLOUD} --set scene.params.output=trees/table.bt --out ${CMAKE_CURRENT_BINARY_DIR}/octo_out --quiet)
# A removed parameter is refused by name, with what became of it.
recede_bad_input(param_removed 2 "key 'controller\\.params\\.collision_stride'.*plugin 'mpc\\.convex_regions' no longer has parameter 'collision_stride': it was removed; it had no effect.*check_resolution_rad" validate ${PROJECT_SOURCE_DIR}/configs/experiments/convex_map1.yaml --set controller.params.collision_stride=5)
