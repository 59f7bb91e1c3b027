# collision: fcl — FCL 0.7 backend (library) + its thin plugin module.
add_library(recede_fcl_backend STATIC fcl_backend.cpp)
target_include_directories(recede_fcl_backend PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(recede_fcl_backend PUBLIC recede_core PRIVATE fcl recede_mesh recede_warnings)
set_target_properties(recede_fcl_backend PROPERTIES POSITION_INDEPENDENT_CODE ON)

recede_add_plugin(NAME fcl SOURCES fcl_plugin.cpp LIBRARIES recede_fcl_backend)
