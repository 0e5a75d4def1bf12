find_package(benchmark REQUIRED)

# The bare-Embree reference loops live here, beside the figures they check.
add_library(nde5d_bench_reference STATIC bare_embree.cpp)
target_link_libraries(nde5d_bench_reference PUBLIC nde5d::core nde5d::raycast PRIVATE embree TBB::tbb
                      nde5d_warnings)

add_executable(bench_ray_grid ray_grid_bench.cpp)
target_link_libraries(bench_ray_grid PRIVATE nde5d::plan nde5d_bench_reference nde5d_fixtures
                      benchmark::benchmark TBB::tbb nde5d_warnings)

# The CLI end to end on a 10M-triangle part, each stage beside its bare reference.
add_executable(bench_end_to_end end_to_end_bench.cpp)
target_link_libraries(bench_end_to_end PRIVATE nde5d::io nde5d_bench_reference nde5d_fixtures Open3D::Open3D
                      nlohmann_json::nlohmann_json TBB::tbb nde5d_warnings)
target_include_directories(bench_end_to_end SYSTEM PRIVATE ${NANOFLANN_INCLUDE_DIR})
target_compile_definitions(bench_end_to_end PRIVATE NDE5D_CLI="$<TARGET_FILE:nde5d>")
add_dependencies(bench_end_to_end nde5d)

add_executable(bench_tsp tsp_bench.cpp)
target_link_libraries(bench_tsp PRIVATE nde5d::order nde5d_warnings)
target_compile_definitions(bench_tsp PRIVATE NDE5D_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")

add_executable(bench_reconstruct reconstruct_bench.cpp)
target_link_libraries(bench_reconstruct PRIVATE nde5d::pipeline nde5d_scenes Open3D::Open3D
                      nlohmann_json::nlohmann_json TBB::tbb nde5d_warnings)

add_executable(bench_check check_bench.cpp)
target_link_libraries(bench_check PRIVATE nde5d::motion nde5d::plan nde5d::order nde5d_fixtures
                      benchmark::benchmark TBB::tbb nde5d_warnings)

add_executable(bench_transit transit_bench.cpp)
target_link_libraries(bench_transit PRIVATE nde5d::motion nde5d_fixtures benchmark::benchmark
                      nde5d_warnings)

add_executable(bench_ik ik_bench.cpp)
target_link_libraries(bench_ik PRIVATE nde5d::kin benchmark::benchmark TBB::tbb nde5d_warnings)

add_executable(bench_reconstruct_family reconstruct_family_bench.cpp)
target_link_libraries(bench_reconstruct_family PRIVATE nde5d::pipeline nde5d::depth
                      nde5d_scene_score Open3D::Open3D TBB::tbb nde5d_warnings)

add_executable(bench_fuse fuse_bench.cpp)
target_link_libraries(bench_fuse PRIVATE nde5d::nde nde5d::plan nde5d::order nde5d::io
                      nde5d::pipeline
                      nde5d_fixtures TBB::tbb nde5d_warnings)

add_executable(bench_viewer viewer_bench.cpp)
target_link_libraries(bench_viewer PRIVATE nde5d::viz nlohmann_json::nlohmann_json nde5d_warnings)

add_executable(bench_plan_surface plan_surface_bench.cpp)
target_link_libraries(bench_plan_surface PRIVATE nde5d::plan nde5d_bench_reference nde5d_fixtures
                      benchmark::benchmark TBB::tbb nde5d_warnings)
