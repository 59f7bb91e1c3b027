add_executable(recede main.cpp commands.cpp)
target_link_libraries(recede PRIVATE recede_core CLI11::CLI11 recede_warnings)
set_target_properties(recede PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/bin")
install(TARGETS recede RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
