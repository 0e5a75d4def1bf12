find_package(GTest REQUIRED)
include(GoogleTest)

# Data shipped with the tests, and the optional shared data set beside the
# checkout (tests that need it skip when it is absent).
set(NDE5D_TEST_DATA_DIR "${PROJECT_SOURCE_DIR}/tests/data")
set(NDE5D_SHARED_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data")

# The spacing family of the plan tests joins the fixture library (made in the
# top-level CMakeLists.txt); its top_down() needs plan::look_at_frame.
target_sources(nde5d_fixtures PRIVATE fixtures/spacing_family.cpp)
target_link_libraries(nde5d_fixtures PUBLIC nde5d::plan)
# Running the CLI, and the bad-input rows its tests record (docs/bad-input.md).
target_sources(nde5d_fixtures PRIVATE fixtures/cli.cpp)
target_link_libraries(nde5d_fixtures PRIVATE GTest::gtest)
target_include_directories(nde5d_fixtures PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_compile_definitions(nde5d_fixtures PRIVATE
  NDE5D_CLI="$<TARGET_FILE:nde5d>" NDE5D_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  NDE5D_BAD_INPUT_DIR="${CMAKE_CURRENT_BINARY_DIR}/bad_input")

function(nde5d_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} nlohmann_json::nlohmann_json nde5d_fixtures GTest::gtest GTest::gtest_main nde5d_warnings)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(${name} PRIVATE
    NDE5D_TEST_DATA_DIR="${NDE5D_TEST_DATA_DIR}"
    NDE5D_SHARED_DATA_DIR="${NDE5D_SHARED_DATA_DIR}"
    NDE5D_CLI="$<TARGET_FILE:nde5d>"
    NDE5D_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

nde5d_test(core_tests
  SOURCES core/angles_test.cpp core/mesh_test.cpp core/progress_test.cpp core/schema_test.cpp
          core/toolpath_test.cpp core/units_test.cpp core/value_test.cpp
  LIBS nde5d::core)
nde5d_test(io_tests
  SOURCES io/depth_io_test.cpp io/mesh_io_test.cpp io/mesh_repair_test.cpp io/ply_writer_test.cpp
          io/toolpath_io_test.cpp io/staged_output_test.cpp io/depth_tiff_test.cpp
  LIBS nde5d::io nde5d::depth PkgConfig::turbojpeg PkgConfig::tiff Open3D::Open3D)
nde5d_test(raycast_tests
  SOURCES raycast/scene_test.cpp
  LIBS nde5d::raycast)
nde5d_test(depth_tests
  SOURCES depth/deproject_test.cpp depth/filters_test.cpp depth/jump_edges_test.cpp
          depth/scene_family_test.cpp
          depth/virtual_camera_test.cpp
  LIBS nde5d::depth nde5d::io nde5d_scenes)
nde5d_test(recon_tests
  SOURCES recon/accuracy_test.cpp recon/clean_test.cpp recon/joint_registration_test.cpp
          recon/multi_view_test.cpp
          recon/registration_test.cpp recon/surface_test.cpp recon/car_panel_test.cpp
  LIBS nde5d::recon nde5d::plan nde5d::order)
nde5d_test(order_tests
  SOURCES order/raster_order_test.cpp order/tour_test.cpp order/held_karp_test.cpp
          order/segment_order_test.cpp order/tsplib_test.cpp order/organizer_test.cpp
  LIBS nde5d::order)
nde5d_test(plan_tests
  SOURCES plan/ray_grid_test.cpp plan/gantry_grid_test.cpp plan/real_mesh_test.cpp
          plan/slice_test.cpp plan/coverage_test.cpp plan/ray_grid_surface_test.cpp
          plan/face_region_test.cpp
  LIBS nde5d::plan nde5d::order nde5d::io)
nde5d_test(nde_tests
  SOURCES nde/fuse_test.cpp nde/logs_test.cpp nde/image_test.cpp nde/nde_file_test.cpp
          nde/stream_test.cpp
  LIBS nde5d::nde nde5d::plan nde5d::order TBB::tbb PkgConfig::hdf5)
nde5d_test(pipeline_tests
  SOURCES pipeline/certificate_report_test.cpp pipeline/chain_job_test.cpp pipeline/job_test.cpp
          pipeline/memory_budget_test.cpp pipeline/options_test.cpp
          pipeline/progress_test.cpp pipeline/reconstruct_real_test.cpp
  LIBS nde5d::pipeline)
nde5d_test(reconstruct_family_tests
  SOURCES pipeline/reconstruct_family_test.cpp recon/isolate_family_test.cpp
  LIBS nde5d::pipeline nde5d_scene_score)
nde5d_test(cli_tests
  SOURCES cli/cli_test.cpp
  LIBS nde5d::io nde5d::depth nde5d::nde)
add_dependencies(cli_tests nde5d)
nde5d_test(viz_tests
  SOURCES viz/viewer_test.cpp
  LIBS nde5d::viz nde5d::io Open3D::Open3D)
add_dependencies(viz_tests nde5d)
nde5d_test(post_tests
  SOURCES post/post_test.cpp post/golden_test.cpp post/parser_test.cpp post/from_path_test.cpp
          post/post_cli_test.cpp
  LIBS nde5d::post nde5d::io)
add_dependencies(post_tests nde5d)
nde5d_test(kin_tests
  SOURCES kin/ik_test.cpp kin/robot_files_test.cpp kin/path_solve_test.cpp kin/solve_cli_test.cpp
  LIBS nde5d::kin nde5d::io)
add_dependencies(kin_tests nde5d)
nde5d_test(motion_tests
  SOURCES motion/arm_check_test.cpp motion/check_test.cpp motion/link_test.cpp
          motion/check_cli_test.cpp motion/real_part_test.cpp
  LIBS nde5d::motion nde5d::plan nde5d::order nde5d::io nde5d::kin)
add_dependencies(motion_tests nde5d)

# Regenerates examples/vice's capture and meshes (not a test).
add_executable(make_vice_capture ${PROJECT_SOURCE_DIR}/examples/vice/make_capture.cpp)
target_link_libraries(make_vice_capture PRIVATE nde5d_scenes nde5d::io nde5d_warnings)

# The Python module's suite (tests/python, pytest): one CTest case a file,
# with the built package first on the path and the CLI it is compared with.
if(NDE5D_BUILD_PYTHON)
  file(GLOB python_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/python/test_*.py)
  foreach(file ${python_tests})
    get_filename_component(name ${file} NAME_WE)
    string(REPLACE "test_" "" name ${name})
    add_test(NAME Python.${name}
             COMMAND ${NDE5D_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider ${file}
             WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/python)
    set_tests_properties(Python.${name} PROPERTIES ENVIRONMENT
      "PYTHONPATH=${PROJECT_BINARY_DIR}/python;NDE5D_CLI=$<TARGET_FILE:nde5d>;NDE5D_BUILD_DIR=${PROJECT_BINARY_DIR};MPLBACKEND=Agg;PYTHONDONTWRITEBYTECODE=1")
  endforeach()
endif()
