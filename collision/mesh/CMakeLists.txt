# Triangle meshes from any format assimp reads (the only assimp include in recede).
find_package(assimp 5.2 REQUIRED)
add_library(recede_mesh STATIC src/mesh.cpp)
target_include_directories(recede_mesh PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(recede_mesh PUBLIC recede_core PRIVATE assimp::assimp recede_warnings)
set_target_properties(recede_mesh PROPERTIES POSITION_INDEPENDENT_CODE ON)
