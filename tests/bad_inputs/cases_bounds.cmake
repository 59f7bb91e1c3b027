# Bad inputs: bounds (recede_bad_input is defined in cases.cmake).
# recede_bad_case(name exit_code regex [OUT DIR] [SETUP KIND:PATH] [PRE "ARGS"]
#                 [METRICS regex] ARGS...): check_cli.cmake with its optional parts (see there;
#                 several SETUP items as one argument "KIND:PATH|KIND:PATH").
# recede_bad_run(name exit_code regex OUT_DIR ...): the same with `--out OUT_DIR` appended, so a
# stale or false metrics.json in the run folder fails the case.
function(recede_bad_case name exit_code regex)
  cmake_parse_arguments(opt "" "OUT;PRE;METRICS;SETUP" "" ${ARGN})
  string(REPLACE ";" " " args "${opt_UNPARSED_ARGUMENTS}")
  set(extra "")
  if(opt_OUT)
    list(APPEND extra "-DOUT_DIR=${opt_OUT}")
  endif()
  if(opt_SETUP)
    list(APPEND extra "-DSETUP=${opt_SETUP}")
  endif()
  if(opt_PRE)
    list(APPEND extra "-DPRE_ARGS=${opt_PRE}")
  endif()
  if(opt_METRICS)
    list(APPEND extra "-DMETRICS_REGEX=${opt_METRICS}")
  endif()
  add_test(NAME bad_input.${name}
    COMMAND ${CMAKE_COMMAND} "-DRECEDE=$<TARGET_FILE:recede>" "-DARGS=${args}" -DEXIT=${exit_code}
            "-DREGEX=${regex}" ${extra} -P ${BAD}/check_cli.cmake)
endfunction()
function(recede_bad_run name exit_code regex out_dir)
  recede_bad_case(${name} ${exit_code} "${regex}" OUT ${out_dir} ${ARGN} --out ${out_dir} --quiet)
endfunction()

set(BOUNDS ${BAD}/bounds)
set(GEN ${CMAKE_CURRENT_BINARY_DIR}/bad_bounds_generated)
set(RUNS ${CMAKE_CURRENT_BINARY_DIR}/bad_bounds_runs)
set(SCURVE ${PROJECT_SOURCE_DIR}/configs/direct_scurve.yaml)

# The validator must be exact: an approximate backend (a tiny sphere model) is refused, also
# when a run goes through a wall; approximate checkers may only add verdicts.
recede_bad_input(validator_spheres 2 "spheres_validator\\.yaml:[0-9]+:[0-9]+: key 'validation\\.collision\\.plugin'.*'spheres' is not an exact collision backend" validate ${BOUNDS}/spheres_validator.yaml)
recede_bad_run(validator_spheres_run 2 "key 'validation\\.collision\\.plugin'.*not an exact collision backend" ${RUNS}/spheres run ${BOUNDS}/spheres_validator.yaml)
recede_bad_input(validator_fcl_without_self_collision 2 "key 'validation\\.collision\\.params\\.self_collision'.*self_collision must be true" validate ${SCURVE} --set validation.collision.params.self_collision=false)
recede_bad_input(validator_fcl_without_meshes 2 "key 'validation\\.collision\\.params\\.use_meshes'.*use_meshes must be true" validate ${SCURVE} --set validation.collision.params.use_meshes=false)
recede_bad_case(validator_additional_spheres 0 "success: goal reached" OUT ${RUNS}/additional
  METRICS "\"exit_code\": 0.*\"robot_collision_bodies\": [1-9].*\"validated_by\": {[^}]*\"exact\": true.*\"validation\": {.*\"additional\": .*\"plugin\": \"spheres\""
  run ${BOUNDS}/additional_spheres.yaml --out ${RUNS}/additional --quiet)

# validate-trajectory: the columns must agree, the header must name the robot's joints in order,
# time starts at 0, options in range.
set(TRAJ_CONFIG ${PROJECT_SOURCE_DIR}/configs/default.yaml)
recede_bad_input(trajectory_position_jump 4 "consistent: NO.*first violation: t=0 s: positions and velocities disagree: the position of joint 1 moves 1\\.6 rad in 0\\.001 s" validate-trajectory ${TRAJ_CONFIG} ${BOUNDS}/trajectory_jump.csv)
recede_bad_input(trajectory_header_order 2 "trajectory_header\\.csv:1:[0-9]+: header column 2 is 'q_panda_joint2', expected 'q_panda_joint1'" validate-trajectory ${TRAJ_CONFIG} ${BOUNDS}/trajectory_header.csv)
recede_bad_input(trajectory_late_start 2 "trajectory_late_start\\.csv:2:1: the first sample must be at t = 0" validate-trajectory ${TRAJ_CONFIG} ${BOUNDS}/trajectory_late_start.csv)
recede_bad_input(trajectory_resolution_tiny 2 "--resolution-rad must be in \\[1e-05, 0\\.1\\] rad \\(got 1e-12\\)" validate-trajectory ${TRAJ_CONFIG} ${BOUNDS}/trajectory_jump.csv --resolution-rad 1e-12)
recede_bad_input(trajectory_resolution_zero 2 "--resolution-rad must be in" validate-trajectory ${TRAJ_CONFIG} ${BOUNDS}/trajectory_jump.csv --resolution-rad 0)
recede_bad_input(trajectory_stride_zero 2 "--clearance-stride must be in \\[1, 1000000\\] \\(got 0\\)" validate-trajectory ${TRAJ_CONFIG} ${BOUNDS}/trajectory_jump.csv --clearance-stride 0)
# An executed trajectory passes the consistency check (the tolerances reject no honest run).
recede_bad_case(trajectory_of_a_run_is_consistent 0 "consistent: yes.*valid"
  PRE "run ${SCURVE} --out ${RUNS}/scurve_for_trajectory --quiet"
  validate-trajectory ${SCURVE} ${RUNS}/scurve_for_trajectory/trajectory.csv)

# Obstacle sizes, positions and speeds.
recede_bad_input(box_1e10 2 "box_1e10\\.yaml:[0-9]+:[0-9]+: key 'obstacles\\[0\\]\\.size'.*at most 1000 m" validate ${SCURVE} --set scene.params.file=${BOUNDS}/box_1e10.yaml)
recede_bad_run(box_1e10_run 2 "key 'obstacles\\[0\\]\\.size'.*at most 1000 m" ${RUNS}/box run ${SCURVE} --set scene.params.file=${BOUNDS}/box_1e10.yaml)
recede_bad_input(obstacle_far 2 "key 'obstacles\\[0\\]\\.position'.*within \\+-10000 m" validate ${SCURVE} --set scene.params.file=${BOUNDS}/box_far.yaml)
set(DYNAMIC_SLIDE ${PROJECT_SOURCE_DIR}/configs/experiments/dynamic_slide.yaml)
recede_bad_input(obstacle_speed_1e6 2 "speed_1e6\\.yaml:[0-9]+:[0-9]+: key 'obstacles\\[0\\]\\.velocity_m_s'.*moves at up to 1e\\+06 m/s; obstacle speeds must be at most 100 m/s" validate ${DYNAMIC_SLIDE} --set scene.params.file=${BOUNDS}/speed_1e6.yaml)
recede_bad_run(obstacle_speed_1e4_run 2 "key 'obstacles\\[0\\]\\.waypoints'.*moves at up to 10000 m/s" ${RUNS}/speed run ${DYNAMIC_SLIDE} --set scene.params.file=${BOUNDS}/speed_1e4.yaml)
recede_bad_input(online_samples_ceiling 2 "key 'online\\.safety_margin_m'.*obstacle samples per window.*above the ceiling of 10000" validate ${DYNAMIC_SLIDE} --set online.safety_margin_m=1e-9)

# Files: regular files only, YAML expansion bounded, many keys in seconds.
recede_bad_input(validate_dev_zero 2 "/dev/zero.*not a regular file" validate /dev/zero)
recede_bad_case(extends_dev_zero 2 "extends_dev_zero\\.yaml:1:[0-9]+: key 'extends'.*'/dev/zero' is not a regular file"
  SETUP extends_dev_zero:${GEN}/extends_dev_zero.yaml validate ${GEN}/extends_dev_zero.yaml)
recede_bad_case(extends_dev_zero_run 2 "'/dev/zero' is not a regular file" OUT ${RUNS}/extends
  SETUP extends_dev_zero:${GEN}/extends_dev_zero_run.yaml
  run ${GEN}/extends_dev_zero_run.yaml --out ${RUNS}/extends --quiet)
recede_bad_case(alias_bomb 2 "alias_bomb\\.yaml:[0-9]+:[0-9]+: .*expands to more than 1000000 nodes"
  SETUP alias_bomb:${GEN}/alias_bomb.yaml validate ${GEN}/alias_bomb.yaml)
recede_bad_case(alias_bomb_run 2 "expands to more than 1000000 nodes" OUT ${RUNS}/alias
  SETUP alias_bomb:${GEN}/alias_bomb_run.yaml run ${GEN}/alias_bomb_run.yaml --out ${RUNS}/alias --quiet)
recede_bad_case(keys_500000 2 "many_keys\\.yaml:1:[0-9]+: key 'k000000'.*unknown key 'k000000' in the pipeline config"
  SETUP many_keys:${GEN}/many_keys.yaml validate ${GEN}/many_keys.yaml)

# Execution and validation numbers, and the work they imply.
recede_bad_input(control_period_1e-9 2 "key 'execution\\.control_period_s'.*parameter 'control_period_s': value 1e-09 is out of range \\[1e-05, 1\\] s" validate ${SCURVE} --set execution.control_period_s=1e-9)
recede_bad_run(control_period_1e-9_run 2 "parameter 'control_period_s': value 1e-09 is out of range \\[1e-05, 1\\] s" ${RUNS}/period run ${SCURVE} --set execution.control_period_s=1e-9)
recede_bad_input(resolution_1e-12 2 "key 'validation\\.resolution_rad'.*parameter 'resolution_rad': value 1e-12 is out of range \\[1e-05, 0\\.1\\] rad" validate ${SCURVE} --set validation.resolution_rad=1e-12)
recede_bad_input(max_duration_huge 2 "key 'execution\\.max_duration_s'.*parameter 'max_duration_s': value 1e\\+09 is out of range \\[5e-324, 3600\\] s" validate ${SCURVE} --set execution.max_duration_s=1e9)
recede_bad_input(control_work_ceiling 2 "key 'execution\\.control_period_s'.*control steps.*above the ceiling of 5e\\+07: raise execution\\.control_period_s" validate ${SCURVE} --set execution.control_period_s=1e-5)
recede_bad_input(validation_work_ceiling 2 "key 'validation\\.resolution_rad'.*above the ceiling of 1e\\+09: raise validation\\.resolution_rad" validate ${SCURVE} --set execution.max_duration_s=600 --set validation.resolution_rad=1e-5)
recede_bad_input(seed_negative 2 "key 'seed'.*section 'top', parameter 'seed': value -1 is out of range \\[0, 9007199254740992\\]" validate ${SCURVE} --set seed=-1)
recede_bad_run(seed_too_large 2 "--seed must be in \\[0, 2\\^53" ${RUNS}/seed run ${SCURVE} --seed 9007199254740993)
recede_bad_input(planner_time_limit_huge 2 "key 'planner\\.time_limit_s'.*parameter 'time_limit_s': value 1e\\+09 is out of range \\[5e-324, 3600\\] s" validate ${SCURVE} --set planner.time_limit_s=1e9)

# experiment --pairs: [1, 100000]; 0 is refused, not the config's 200.
set(P2P ${PROJECT_SOURCE_DIR}/configs/experiments/p2p_200.yaml)
recede_bad_input(experiment_pairs_zero 2 "experiment: --pairs must be in \\[1, 100000\\] \\(got 0\\)" experiment p2p ${P2P} --pairs 0 --out ${RUNS}/p2p_zero)
recede_bad_input(experiment_pairs_too_many 2 "--pairs must be in \\[1, 100000\\]" experiment p2p ${P2P} --pairs 100001 --out ${RUNS}/p2p_many)
recede_bad_input(experiment_dynamic_runs_zero 2 "--pairs must be in \\[1, 100000\\] \\(got 0\\)" experiment dynamic ${PROJECT_SOURCE_DIR}/configs/experiments/dynamic_random.yaml --pairs 0 --out ${RUNS}/dyn_zero)
