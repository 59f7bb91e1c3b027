# The installed SDK: recede::core (+ recede::conformance, the installed suite headers), the CMake
# package recedeConfig.cmake / recedeConfigVersion.cmake in <prefix>/lib/cmake/recede, and
# RecedePlugin.cmake so that an outside project can do
#
#   find_package(recede 0.1 REQUIRED)
#   recede_add_plugin(NAME my_planner SOURCES my_planner.cpp)
#
# The public headers, librecede_core, the built-in plugins and the `recede` CLI are installed by
# their own CMakeLists; this file adds the export set and the package files.
include(CMakePackageConfigHelpers)

set(RECEDE_CMAKE_INSTALL_DIR "${CMAKE_INSTALL_LIBDIR}/cmake/recede")

set_target_properties(recede_core PROPERTIES EXPORT_NAME core)

# The conformance suite bodies (header-only, recede::core API only) for out-of-tree plugins.
add_library(recede_conformance INTERFACE)
target_include_directories(recede_conformance INTERFACE
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/tests/conformance/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(recede_conformance INTERFACE recede_core)
set_target_properties(recede_conformance PROPERTIES EXPORT_NAME conformance)
install(TARGETS recede_conformance EXPORT recedeTargets)
install(DIRECTORY "${PROJECT_SOURCE_DIR}/tests/conformance/include/recede"
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.hpp")

# The reference robot of the conformance suite (`recede conformance` looks in
# <prefix>/share/recede/robots/panda when --robot is not given).
install(DIRECTORY "${PROJECT_SOURCE_DIR}/configs/robots/panda"
        DESTINATION ${CMAKE_INSTALL_DATADIR}/recede/robots)

# The data (data/README.md): the reference Panda, the MotionBenchMaker problems and the paper's maps
# for installed configs and benchmarks, and the conformance suite's scene fixtures, which
# `recede conformance` finds in <prefix>/share/recede/data/conformance.
install(DIRECTORY "${PROJECT_SOURCE_DIR}/data/" DESTINATION ${CMAKE_INSTALL_DATADIR}/recede/data)

install(EXPORT recedeTargets
  NAMESPACE recede::
  FILE recedeTargets.cmake
  DESTINATION "${RECEDE_CMAKE_INSTALL_DIR}")

file(STRINGS "${PROJECT_SOURCE_DIR}/core/include/recede/abi.hpp" _recede_abi_line
     REGEX "^#define RECEDE_ABI_VERSION [0-9]+")
string(REGEX REPLACE "^#define RECEDE_ABI_VERSION ([0-9]+).*" "\\1" RECEDE_ABI_VERSION_FROM_HEADER
       "${_recede_abi_line}")
configure_package_config_file(
  "${PROJECT_SOURCE_DIR}/cmake/recedeConfig.cmake.in"
  "${PROJECT_BINARY_DIR}/cmake/recedeConfig.cmake"
  INSTALL_DESTINATION "${RECEDE_CMAKE_INSTALL_DIR}"
  PATH_VARS CMAKE_INSTALL_INCLUDEDIR RECEDE_PLUGIN_INSTALL_DIR)
# The package version is the semantic version of project(); a plugin ABI change always comes
# with a new major version, so SameMajorVersion is the right compatibility (docs/versioning.md).
write_basic_package_version_file(
  "${PROJECT_BINARY_DIR}/cmake/recedeConfigVersion.cmake"
  VERSION ${PROJECT_VERSION}
  COMPATIBILITY SameMajorVersion)
install(FILES
  "${PROJECT_BINARY_DIR}/cmake/recedeConfig.cmake"
  "${PROJECT_BINARY_DIR}/cmake/recedeConfigVersion.cmake"
  "${PROJECT_SOURCE_DIR}/cmake/RecedePlugin.cmake"
  DESTINATION "${RECEDE_CMAKE_INSTALL_DIR}")
