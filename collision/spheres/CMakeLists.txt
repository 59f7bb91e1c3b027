# collision: spheres — sphere models + spherizer (library), the SIMD-friendly checker (library),
# and its thin plugin module.
find_package(octomap REQUIRED)

# Sphere model I/O and the spherizer (used by `recede spherize` and the tests).
add_library(recede_spheres_model STATIC src/sphere_model.cpp src/spherize.cpp)
target_include_directories(recede_spheres_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(recede_spheres_model PUBLIC recede_core PRIVATE recede_mesh recede_warnings)
set_target_properties(recede_spheres_model PROPERTIES POSITION_INDEPENDENT_CODE ON)

# The kernel: plain arrays only; the AVX2 TU gets -mavx2 -mfma, the AVX-512 TU (16 lanes)
# -mavx512f/dq/vl (both runtime-checked, scalar/SSE2 fallback in the generic TU). No Eigen/FCL
# types in these files: the ISA flags change their size and alignment (an ABI mismatch).
add_library(recede_spheres_kernel STATIC src/sphere_kernel_generic.cpp src/sphere_kernel_avx2.cpp
  src/sphere_kernel_avx512.cpp)
target_compile_options(recede_spheres_kernel PRIVATE -O3 -fno-math-errno -Wno-psabi)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  set_source_files_properties(src/sphere_kernel_avx2.cpp PROPERTIES
    COMPILE_OPTIONS "-mavx2;-mfma;-ffp-contract=fast" COMPILE_DEFINITIONS RECEDE_SPHERES_AVX2)
  # 16 lanes per block where the CPU has AVX-512 F/DQ/VL (checked at run time).
  set_source_files_properties(src/sphere_kernel_avx512.cpp PROPERTIES
    COMPILE_OPTIONS "-mavx2;-mfma;-mavx512f;-mavx512dq;-mavx512vl;-ffp-contract=fast"
    COMPILE_DEFINITIONS RECEDE_SPHERES_AVX512)
endif()
target_link_libraries(recede_spheres_kernel PRIVATE recede_warnings)
set_target_properties(recede_spheres_kernel PROPERTIES POSITION_INDEPENDENT_CODE ON)

# The checker: construction (spheres_checker: frames, link spheres, self pairs), obstacle
# preparation (obstacle_geometry: mesh boxes; near_obstacles: near lists, BVHs), self-pair tables
# (pair_tables), bounding balls (sphere_bounds) and the queries (spheres_queries).
add_library(recede_spheres_backend STATIC spheres_checker.cpp spheres_queries.cpp
  obstacle_geometry.cpp near_obstacles.cpp pair_tables.cpp sphere_bounds.cpp src/octree_boxes.cpp)
target_include_directories(recede_spheres_backend PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(recede_spheres_backend SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
target_link_libraries(recede_spheres_backend
  PUBLIC recede_core recede_spheres_model
  PRIVATE recede_spheres_kernel recede_mesh ${OCTOMAP_LIBRARIES} recede_warnings)
set_target_properties(recede_spheres_backend PROPERTIES POSITION_INDEPENDENT_CODE ON)

recede_add_plugin(NAME spheres SOURCES spheres_plugin.cpp LIBRARIES recede_spheres_backend)

if(RECEDE_BUILD_TESTS)
  add_executable(recede_spheres_test test/spherize_test.cpp test/spheres_backend_test.cpp)
  target_link_libraries(recede_spheres_test PRIVATE recede_spheres_backend recede_fcl_backend
    recede_mesh GTest::gtest_main recede_warnings)
  target_include_directories(recede_spheres_test SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
  target_link_libraries(recede_spheres_test PRIVATE ${OCTOMAP_LIBRARIES})
  target_compile_definitions(recede_spheres_test PRIVATE
    RECEDE_DATA_DIR="${PROJECT_SOURCE_DIR}/data" RECEDE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    RECEDE_SPHERES_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  gtest_discover_tests(recede_spheres_test DISCOVERY_TIMEOUT 60)
endif()

if(RECEDE_BUILD_BENCH)
  # bench/spheres_bench.cpp, declared here next to the libraries it measures.
  add_executable(recede_spheres_bench ${PROJECT_SOURCE_DIR}/bench/spheres_bench.cpp)
  target_link_libraries(recede_spheres_bench PRIVATE recede_spheres_backend recede_fcl_backend
    benchmark::benchmark recede_warnings)
  target_compile_definitions(recede_spheres_bench PRIVATE
    RECEDE_DATA_DIR="${PROJECT_SOURCE_DIR}/data" RECEDE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  set_target_properties(recede_spheres_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/bench")
endif()
