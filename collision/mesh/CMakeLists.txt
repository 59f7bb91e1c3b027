# Triangle meshes from any format assimp reads (the only assimp include in recede).
find_package(assimp 5.2 REQUIRED)
# recede_ply: the PLY reader of meshes and point clouds (no assimp).
add_library(recede_ply STATIC src/ply.cpp)
target_include_directories(recede_ply PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(recede_ply PUBLIC recede_core PRIVATE recede_warnings)
set_target_properties(recede_ply PROPERTIES POSITION_INDEPENDENT_CODE ON)
add_library(recede_mesh STATIC src/mesh.cpp)
target_include_directories(recede_mesh PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(recede_mesh PUBLIC recede_core PRIVATE recede_ply assimp::assimp recede_warnings)
set_target_properties(recede_mesh PROPERTIES POSITION_INDEPENDENT_CODE ON)

if(RECEDE_BUILD_TESTS)
  add_executable(recede_mesh_test test/mesh_test.cpp)
  target_link_libraries(recede_mesh_test PRIVATE recede_mesh recede_fcl_backend GTest::gtest_main
                        recede_warnings)
  target_compile_definitions(recede_mesh_test PRIVATE
    RECEDE_DATA_DIR="${PROJECT_SOURCE_DIR}/data" RECEDE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(recede_mesh_test DISCOVERY_TIMEOUT 60)
endif()
