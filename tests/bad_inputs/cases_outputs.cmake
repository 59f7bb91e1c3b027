# Bad inputs: outputs (recede_bad_input is defined in cases.cmake; recede_bad_case and
# recede_bad_run in cases_bounds.cmake). A failed run never leaves a metrics.json that claims
# success: it says `success: false` with the error and the exit code.
set(OUTS ${CMAKE_CURRENT_BINARY_DIR}/bad_outputs)
set(SCURVE ${PROJECT_SOURCE_DIR}/configs/direct_scurve.yaml)

# A previous run's metrics.json (success: true) is replaced whatever the failure.
recede_bad_case(stale_metrics_missing_config 2 "nope\\.yaml.*cannot open file"
  OUT ${OUTS}/missing METRICS "\"exit_code\": 2.*\"success\": false"
  run ${BAD}/nope.yaml --out ${OUTS}/missing --quiet)
recede_bad_run(stale_metrics_exit_2 2 "key 'controler'.*did you mean 'controller'" ${OUTS}/exit2
  METRICS "\"error\": \"[^\"]*key 'controler'.*\"exit_code\": 2" run ${SCURVE} --set controler.plugin=scurve)
recede_bad_run(stale_metrics_exit_3 3 "unknown planner 'drect'" ${OUTS}/exit3
  METRICS "\"error\": \"[^\"]*unknown planner 'drect'.*\"exit_code\": 3" run ${SCURVE} --set planner.plugin=drect)
recede_bad_run(stale_metrics_exit_4 4 "planner 'direct' returned infeasible" ${OUTS}/exit4
  METRICS "\"error\": \"planner 'direct' returned infeasible.*\"exit_code\": 4.*\"success\": false" run ${BAD}/blocked.yaml)
recede_bad_run(metrics_of_a_success 0 "success: goal reached" ${OUTS}/success
  METRICS "\"error\": null.*\"exit_code\": 0.*\"success\": true" run ${SCURVE})

# --out problems are usage errors with a message, before anything runs.
recede_bad_case(out_under_a_regular_file 2 "output folder '[^']*a_file/run' \\(--out\\) cannot be created"
  SETUP file:${OUTS}/a_file run ${SCURVE} --out ${OUTS}/a_file/run --quiet)
recede_bad_case(out_is_a_regular_file 2 "output folder '[^']*out_file' \\(--out\\) cannot be created"
  SETUP file:${OUTS}/out_file run ${SCURVE} --out ${OUTS}/out_file --quiet)
recede_bad_case(metrics_cannot_be_written 2 "cannot write '[^']*metrics_folder/metrics\\.json'"
  SETUP dir:${OUTS}/metrics_folder/metrics.json run ${SCURVE} --out ${OUTS}/metrics_folder --quiet)

# Every write is checked: a table written through /dev/full fails (exit 2 naming the file) and
# the previous table stays.
set(P2P ${PROJECT_SOURCE_DIR}/configs/experiments/p2p_200.yaml)
recede_bad_case(write_to_dev_full 2 "cannot write '[^']*trials\\.csv\\.partial': No space left on device"
  SETUP dev_full:${OUTS}/p2p_full/trials.csv.partial
  experiment p2p ${P2P} --pairs 1 --out ${OUTS}/p2p_full)
