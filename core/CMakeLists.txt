configure_file(include/recede/version.hpp.in "${CMAKE_CURRENT_BINARY_DIR}/include/recede/version.hpp" @ONLY)

add_library(recede_core SHARED
  src/config.cpp
  src/config_yaml.cpp
  src/error.cpp
  src/geometry.cpp
  src/interfaces.cpp
  src/joint_limits.cpp
  src/params.cpp
  src/pipeline/conclude.cpp
  src/pipeline/metrics.cpp
  src/pipeline/online_run.cpp
  src/pipeline/outputs.cpp
  src/pipeline/pipeline.cpp
  src/pipeline/resolved_config.cpp
  src/pipeline/sections.cpp
  src/pipeline/setup.cpp
  src/pipeline/static_run.cpp
  src/online.cpp
  src/online/brake.cpp
  src/online/checkers.cpp
  src/online/common.cpp
  src/online/escape.cpp
  src/online/loop.cpp
  src/online/moving_replan.cpp
  src/online/prediction.cpp
  src/online/safety.cpp
  src/online/straight_move.cpp
  src/preflight.cpp
  src/registry.cpp
  src/robot_model.cpp
  src/scene.cpp
  src/statistics.cpp
  src/trajectory.cpp
  src/urdf_loader.cpp
  src/urdf_scan.cpp src/model_input.cpp
  src/validator.cpp)
add_library(recede::core ALIAS recede_core)
target_include_directories(recede_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(recede_core
  PUBLIC Eigen3::Eigen Boost::headers
  PRIVATE yaml-cpp urdfdom::urdfdom_model tinyxml2::tinyxml2 Boost::filesystem ${CMAKE_DL_LIBS}
          nlohmann_json::nlohmann_json recede_warnings)
target_compile_definitions(recede_core PRIVATE
  RECEDE_BUILD_CORE_DIR="${CMAKE_CURRENT_BINARY_DIR}"
  RECEDE_BUILD_PLUGIN_DIR="${RECEDE_BUILD_PLUGIN_DIR}")
set_target_properties(recede_core PROPERTIES
  OUTPUT_NAME recede_core
  VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR})
install(TARGETS recede_core EXPORT recedeTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/recede DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.hpp")
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/include/recede/version.hpp" DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/recede)

if(RECEDE_BUILD_TESTS)
  add_subdirectory(test)
endif()
