add_executable(recede main.cpp commands.cpp conformance.cpp experiment.cpp validate_trajectory.cpp
  child_process.cpp isolation.cpp schema.cpp)
target_link_libraries(recede PRIVATE recede_core CLI11::CLI11 recede_warnings)
# `recede experiment` times the MPC's re-solve steps with its schedule (recede/mpc/receding_horizon.hpp).
target_link_libraries(recede PRIVATE recede_qp)
# `recede conformance`: the suite headers; the source tree's Panda and scene fixtures are the
# defaults when recede runs from the build tree (installed: <prefix>/share/recede/...).
target_include_directories(recede PRIVATE "${PROJECT_SOURCE_DIR}/tests/conformance/include")
target_compile_definitions(recede PRIVATE
  RECEDE_SOURCE_ROBOT_DIR="${PROJECT_SOURCE_DIR}/configs/robots/panda"
  RECEDE_SOURCE_FIXTURES_DIR="${PROJECT_SOURCE_DIR}/data/conformance")
set_target_properties(recede PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/bin")
install(TARGETS recede RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# `recede bench` (MotionBenchMaker problem folders).
target_sources(recede PRIVATE bench.cpp)
target_link_libraries(recede PRIVATE recede_mbm)
# `recede spherize` (collision/spheres): covering sphere models.
target_sources(recede PRIVATE spherize.cpp)
target_link_libraries(recede PRIVATE recede_spheres_model)
# `recede bench EXPERIMENT.yaml` (sweep runner, SQLite + OMPL logs, shards, merge) and `recede report`.
find_package(SQLite3 REQUIRED)
target_sources(recede PRIVATE bench_db.cpp bench_sweep.cpp report.cpp)
# report's clearance uses the fcl backend linked in: it runs no plugin code on a results folder.
target_link_libraries(recede PRIVATE SQLite::SQLite3 recede_fcl_backend)
target_compile_definitions(recede PRIVATE
  RECEDE_REPORT_SCRIPT="${PROJECT_SOURCE_DIR}/scripts/report/recede_report.py")
install(FILES "${PROJECT_SOURCE_DIR}/scripts/report/recede_report.py" DESTINATION share/recede)
# `recede regions` (controllers/convex_regions): region generation and the convex-region experiment.
target_sources(recede PRIVATE regions.cpp)
target_link_libraries(recede PRIVATE recede_regions)
