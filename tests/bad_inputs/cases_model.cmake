# Bad inputs: the robot model (URDF, SRDF, meshes) (recede_bad_input is defined in cases.cmake).
set(MODEL ${BAD}/model)
set(MODEL_GEN ${CMAKE_CURRENT_BINARY_DIR}/bad_model)
set(PANDA_URDF ${PROJECT_SOURCE_DIR}/configs/robots/panda/panda.urdf)

# Large and derived models are written at test time (model/generate.cmake), not committed.
add_test(NAME bad_input.model_generate
  COMMAND ${CMAKE_COMMAND} -DOUT=${MODEL_GEN} -DPANDA=${PANDA_URDF} -P ${MODEL}/generate.cmake)
set_tests_properties(bad_input.model_generate PROPERTIES FIXTURES_SETUP recede_bad_models)
function(recede_bad_model name exit_code regex)
  recede_bad_input(${name} ${exit_code} "${regex}" ${ARGN})
  set_tests_properties(bad_input.${name} PROPERTIES FIXTURES_REQUIRED recede_bad_models)
endfunction()

# Malformed collision radii: urdfdom would drop those elements and the run would drive through
# the wall with success: true (the validator uses the same model). Now the run does not start.
recede_bad_model(model_collision_nan_run 2 "panda_nan_radius\\.urdf:[0-9]+: link 'panda_link0' collision 'panda_link0_cylinder0': <cylinder radius=.nan.> must be 1 positive finite number" run ${DEFAULT} --set robot.urdf=${MODEL_GEN}/panda_nan_radius.urdf --out ${CMAKE_CURRENT_BINARY_DIR}/bad_model_nan --quiet)
recede_bad_model(model_visual_without_collision 2 "panda_visual_link8\\.urdf:[0-9]+: link 'panda_link8' has <visual> but no <collision> geometry.*robot\\.allow_links_without_collision" validate ${DEFAULT} --set robot.urdf=${MODEL_GEN}/panda_visual_link8.urdf)
recede_bad_model(model_visual_without_collision_allowed 0 "" validate ${DEFAULT} --set robot.urdf=${MODEL_GEN}/panda_visual_link8.urdf "--set" "robot.allow_links_without_collision=[panda_link8]")
recede_bad_input(model_allow_unknown_link 2 "key 'robot\\.allow_links_without_collision\\[0\\]': 'panda_link88' is not a link of .*panda\\.urdf" validate ${DEFAULT} "--set" "robot.allow_links_without_collision=[panda_link88]")
recede_bad_input(model_allow_link_with_collision 2 "key 'robot\\.allow_links_without_collision\\[0\\]': link 'panda_link1' has collision geometry" validate ${DEFAULT} "--set" "robot.allow_links_without_collision=[panda_link1]")
recede_bad_input(model_allow_not_a_list 2 "key 'robot\\.allow_links_without_collision'.*expected a list of link names" validate ${DEFAULT} --set robot.allow_links_without_collision=panda_link8)
recede_bad_input(model_no_collision_geometry 2 "bare\\.urdf: robot 'bare' has no collision geometry at all" validate ${DEFAULT} --set robot.urdf=${MODEL}/bare.urdf)
# Ceilings: refused before parsing, quickly (the link walk is iterative, pair set-up O(n^2)).
recede_bad_model(model_10000_links 2 "links_10000\\.urdf:[0-9]+: URDF has 10000 links; recede reads at most 1000" validate ${DEFAULT} --set robot.urdf=${MODEL_GEN}/links_10000.urdf)
recede_bad_model(model_5000_fixed_links 2 "fixed_5000\\.urdf:[0-9]+: URDF has 5008 links; recede reads at most 1000" validate ${DEFAULT} --set robot.urdf=${MODEL_GEN}/fixed_5000.urdf)
# Input files that are not regular files.
recede_bad_model(model_urdf_fifo 2 "fifo\\.urdf.*not a regular file" validate ${DEFAULT} --set robot.urdf=${MODEL_GEN}/fifo.urdf)
recede_bad_input(model_urdf_dev_zero 2 "/dev/zero.*not a regular file" validate ${DEFAULT} --set robot.urdf=/dev/zero)
recede_bad_input(model_urdf_folder 2 "model.*not a regular file" validate ${DEFAULT} --set robot.urdf=${MODEL})
recede_bad_input(model_srdf_folder 2 "model.*not a regular file" validate ${DEFAULT} --set robot.srdf=${MODEL})
# SRDF named states: finite and within the URDF's position limits.
recede_bad_input(model_srdf_nan_state 2 "nan_state\\.srdf:6: SRDF group_state 'ready' joint 'panda_joint2': value 'nan' is not one finite number" validate ${DEFAULT} --set robot.srdf=${MODEL}/nan_state.srdf)
recede_bad_input(model_srdf_state_outside_limits 2 "state_outside\\.srdf:8: SRDF group_state 'ready' joint 'panda_joint4' = 1\\.0+ is outside the URDF position limits" validate ${DEFAULT} --set robot.srdf=${MODEL}/state_outside.srdf)
# `recede spherize`: no geometry, options out of range.
set(SPHERES_OUT ${CMAKE_CURRENT_BINARY_DIR}/bad_model_spheres.yaml)
recede_bad_input(spherize_no_collision_geometry 2 "bare\\.urdf: robot 'bare' has no collision geometry at all" spherize ${MODEL}/bare.urdf --out ${SPHERES_OUT})
recede_bad_input(spherize_element_size_negative 2 "spherize: --element-size-m must be in \\[0\\.001, 1\\] m \\(got -1\\)" spherize ${PANDA_URDF} --element-size-m -1 --out ${SPHERES_OUT})
recede_bad_input(spherize_element_size_nan 2 "spherize: --element-size-m must be in \\[0\\.001, 1\\] m \\(got nan\\)" spherize ${PANDA_URDF} --element-size-m nan --out ${SPHERES_OUT})
recede_bad_input(spherize_spheres_zero 2 "spherize: --spheres must be in \\[1, 10000\\] \\(got 0\\)" spherize ${PANDA_URDF} --spheres 0 --out ${SPHERES_OUT})
recede_bad_input(spherize_max_excess_zero 2 "spherize: --max-excess-m must be in \\(0, 1\\] m \\(got 0\\)" spherize ${PANDA_URDF} --method cover --max-excess-m 0 --out ${SPHERES_OUT})
recede_bad_input(spherize_grid_zero 2 "spherize: --grid-m must be in \\[0\\.001, 1\\] m \\(got 0\\)" spherize ${PANDA_URDF} --method cover --grid-m 0 --out ${SPHERES_OUT})
