# recede_add_plugin(NAME <name> SOURCES <src>... [LIBRARIES <lib>...] [NO_INSTALL] [OUTPUT_DIR <dir>])
#
# Creates a plugin: a MODULE library (dlopen()ed, never linked) with hidden visibility (the
# RECEDE_PLUGIN alias is still exported), linked to recede::core, written to the plugin folder
# the core searches, and installed to <prefix>/lib/recede/plugins. The same function ships in the
# installed CMake package for out-of-tree plugins.
function(recede_add_plugin)
  cmake_parse_arguments(P "NO_INSTALL" "NAME;OUTPUT_DIR" "SOURCES;LIBRARIES" ${ARGN})
  if(NOT P_NAME OR NOT P_SOURCES)
    message(FATAL_ERROR "recede_add_plugin: NAME and SOURCES are required")
  endif()
  set(target "recede_plugin_${P_NAME}")
  add_library(${target} MODULE ${P_SOURCES})
  if(TARGET recede_core)
    target_link_libraries(${target} PRIVATE recede_core ${P_LIBRARIES})
    if(TARGET recede_warnings)
      target_link_libraries(${target} PRIVATE recede_warnings)
    endif()
  else()
    target_link_libraries(${target} PRIVATE recede::core ${P_LIBRARIES})
  endif()
  if(NOT P_OUTPUT_DIR)
    if(DEFINED RECEDE_BUILD_PLUGIN_DIR)
      set(P_OUTPUT_DIR "${RECEDE_BUILD_PLUGIN_DIR}")
    else()
      set(P_OUTPUT_DIR "${CMAKE_CURRENT_BINARY_DIR}")
    endif()
  endif()
  set_target_properties(${target} PROPERTIES
    PREFIX "lib"
    OUTPUT_NAME "recede_${P_NAME}"
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON
    CXX_STANDARD 20
    CXX_STANDARD_REQUIRED ON
    LIBRARY_OUTPUT_DIRECTORY "${P_OUTPUT_DIR}")
  if(NOT P_NO_INSTALL)
    if(NOT DEFINED RECEDE_PLUGIN_INSTALL_DIR)
      set(RECEDE_PLUGIN_INSTALL_DIR "lib/recede/plugins")
    endif()
    install(TARGETS ${target} LIBRARY DESTINATION "${RECEDE_PLUGIN_INSTALL_DIR}")
  endif()
endfunction()
