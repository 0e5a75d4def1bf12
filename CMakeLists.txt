cmake_minimum_required(VERSION 3.25)
project(nde5d VERSION 0.1.0 LANGUAGES CXX)

set(NDE5D_TOP_LEVEL OFF)
if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(NDE5D_TOP_LEVEL ON)
endif()

option(NDE5D_BUILD_TESTS "Build the GoogleTest suite" ${NDE5D_TOP_LEVEL})
option(NDE5D_BUILD_BENCH "Build the Google Benchmark binaries" ${NDE5D_TOP_LEVEL})
option(NDE5D_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(NDE5D_WERROR "Treat warnings as errors" ${NDE5D_TOP_LEVEL})
option(NDE5D_FUZZ "Build the libFuzzer targets in fuzz/ (clang; docs/fuzzing.md)" OFF)
if(NDE5D_FUZZ)
  # Every object is instrumented for libFuzzer, ASan and UBSan: the fuzz
  # targets and the sanitized test suite (scripts/sanitize) share one build.
  # No benchmarks, and no -Werror (clang's warnings are not g++'s).
  set(NDE5D_BUILD_BENCH OFF CACHE BOOL "" FORCE)
  set(NDE5D_WERROR OFF CACHE BOOL "" FORCE)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -g -O1)
  add_link_options(-fsanitize=address,undefined)  # fuzz targets add libFuzzer's driver
endif()

# The Python module (python/, docs/python.md) links the static module
# libraries into one shared object, so they are built position-independent.
# Not in a sanitized build: an instrumented module needs the ASan runtime
# loaded before the interpreter, which a plain `import` cannot do.
include(CMakeDependentOption)
cmake_dependent_option(NDE5D_BUILD_PYTHON "Build the Python module (pybind11)" ${NDE5D_TOP_LEVEL}
                       "NOT NDE5D_FUZZ;NOT NDE5D_SANITIZE" OFF)
if(NDE5D_BUILD_PYTHON)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
endif()

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(embree 3 REQUIRED)
find_package(Open3D REQUIRED)  # Debian 12: 0.16.1 (its version file accepts exact matches only)
find_package(TBB REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(spdlog REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(turbojpeg REQUIRED IMPORTED_TARGET libturbojpeg)  # JPEG colour frames
pkg_check_modules(tiff REQUIRED IMPORTED_TARGET libtiff-4>=4.5)  # TIFF depth frames

add_library(nde5d_warnings INTERFACE)
target_compile_options(nde5d_warnings INTERFACE -Wall -Wextra -Wpedantic
                       $<$<BOOL:${NDE5D_WERROR}>:-Werror>)
if(NDE5D_SANITIZE)
  target_compile_options(nde5d_warnings INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer)
  target_link_options(nde5d_warnings INTERFACE -fsanitize=address,undefined)
endif()

# The umbrella nde5d::nde5d: every module adds itself.
add_library(nde5d_all INTERFACE)
add_library(nde5d::nde5d ALIAS nde5d_all)

# nde5d_module(NAME SOURCES... DEPS ...): one library per module (docs/architecture.md).
function(nde5d_module name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC;PRIVATE" ${ARGN})
  add_library(nde5d_${name} ${ARG_SOURCES})
  add_library(nde5d::${name} ALIAS nde5d_${name})
  target_include_directories(nde5d_${name} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
  target_link_libraries(nde5d_${name} PUBLIC ${ARG_PUBLIC} PRIVATE ${ARG_PRIVATE} nde5d_warnings)
  target_link_libraries(nde5d_all INTERFACE nde5d_${name})
endfunction()

# libnanoflann-dev (header only): core's PointTree, for fusion and coverage.
find_path(NANOFLANN_INCLUDE_DIR nanoflann.hpp REQUIRED)
nde5d_module(core
  SOURCES src/core/angles.cpp src/core/mesh.cpp src/core/point_tree.cpp src/core/progress.cpp
          src/core/toolpath.cpp
          src/core/schema.cpp src/core/units.cpp src/core/value.cpp
  PUBLIC Eigen3::Eigen
  PRIVATE yaml-cpp TBB::tbb)
target_include_directories(nde5d_core SYSTEM PRIVATE ${NANOFLANN_INCLUDE_DIR})
nde5d_module(io
  SOURCES src/io/atomic_write.cpp src/io/capture_yaml.cpp src/io/csv_rows.cpp src/io/depth_tiff.cpp src/io/image_io.cpp
          src/io/input_file.cpp src/io/mapped_file.cpp src/io/mesh_io.cpp src/io/mesh_repair.cpp
          src/io/open3d_reader.cpp
          src/io/ply_writer.cpp src/io/read_obj.cpp src/io/read_off.cpp src/io/read_ply.cpp
          src/io/mesh_size.cpp src/io/npy.cpp src/io/read_stl.cpp src/io/staged_output.cpp src/io/text_scanner.cpp
          src/io/toolpath_io.cpp
  PUBLIC nde5d::core
  PRIVATE Open3D::Open3D TBB::tbb yaml-cpp nlohmann_json::nlohmann_json PkgConfig::turbojpeg
          PkgConfig::tiff)
nde5d_module(raycast
  SOURCES src/raycast/scene.cpp src/raycast/triangle_queries.cpp
  PUBLIC nde5d::core
  PRIVATE embree TBB::tbb)
nde5d_module(order
  SOURCES src/order/cost.cpp src/order/greedy.cpp src/order/held_karp.cpp src/order/kd_tree.cpp
          src/order/local_search.cpp src/order/organizer.cpp src/order/raster_order.cpp
          src/order/options_schema.cpp src/order/segment_order.cpp src/order/solve.cpp
          src/order/tsplib.cpp
  PUBLIC nde5d::core
  PRIVATE TBB::tbb)
find_package(urdfdom REQUIRED)  # liburdfdom-dev: URDF chains for the FK cross-check
nde5d_module(kin
  SOURCES src/kin/controller.cpp src/kin/frames.cpp src/kin/options_schema.cpp src/kin/opw.cpp
          src/kin/presets.cpp
          src/kin/path_solve.cpp src/kin/robot.cpp src/kin/robot_yaml.cpp src/kin/timing.cpp
          src/kin/urdf_chain.cpp
  PUBLIC nde5d::core
  PRIVATE urdfdom::urdfdom_model yaml-cpp TBB::tbb)
nde5d_module(depth
  SOURCES src/depth/deproject.cpp src/depth/filters.cpp src/depth/jump_edges.cpp
          src/depth/options_schema.cpp
          src/depth/virtual_camera.cpp
  PUBLIC nde5d::core nde5d::raycast
  PRIVATE TBB::tbb)
nde5d_module(plan
  SOURCES src/plan/claim.cpp src/plan/coverage.cpp src/plan/face_region.cpp src/plan/frame.cpp
          src/plan/gantry_grid.cpp
          src/plan/options_schema.cpp src/plan/planner.cpp
          src/plan/ray_grid.cpp src/plan/slice.cpp
          src/plan/shading_normals.cpp src/plan/surface_frame.cpp
  PUBLIC nde5d::core nde5d::raycast
  PRIVATE TBB::tbb)
pkg_check_modules(fcl REQUIRED IMPORTED_TARGET fcl)  # libfcl-dev: the arm's collision meshes
find_package(ompl REQUIRED)  # libompl-dev: joint-space transits
nde5d_module(motion
  SOURCES src/motion/arm.cpp src/motion/arm_check.cpp src/motion/cell.cpp src/motion/check.cpp
          src/motion/commanded.cpp src/motion/joint_transit.cpp src/motion/link.cpp
          src/motion/options_schema.cpp src/motion/safety.cpp
  PUBLIC nde5d::core nde5d::raycast nde5d::kin
  PRIVATE TBB::tbb spdlog::spdlog PkgConfig::fcl ${OMPL_LIBRARIES})
target_include_directories(nde5d_motion SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})
nde5d_module(recon
  SOURCES src/recon/accuracy.cpp src/recon/clean.cpp src/recon/isolate.cpp
          src/recon/joint_registration.cpp src/recon/multi_view.cpp src/recon/scale.cpp
          src/recon/options_schema.cpp src/recon/registration.cpp src/recon/surface.cpp
  PUBLIC nde5d::core nde5d::depth nde5d::raycast
  PRIVATE Open3D::Open3D TBB::tbb)
# Every executable linking recon waits for OpenMP passively (see the file);
# a shared object cannot have .preinit_array, so the Python module sets the
# policy from nde5d/__init__.py before it loads libgomp.
target_sources(nde5d_recon INTERFACE
  $<BUILD_INTERFACE:$<$<STREQUAL:$<TARGET_PROPERTY:TYPE>,EXECUTABLE>:${PROJECT_SOURCE_DIR}/src/recon/openmp_wait_policy.cpp>>)
find_package(ZLIB REQUIRED)  # the C-scan PNG's deflate stream
pkg_check_modules(hdf5 REQUIRED IMPORTED_TARGET hdf5)  # libhdf5-dev: scan.nde
# libxxhash-dev: the inputs' hashes in report.json (XXH3, gigabytes a second).
pkg_check_modules(xxhash REQUIRED IMPORTED_TARGET libxxhash)
nde5d_module(nde
  SOURCES src/nde/ascan.cpp src/nde/clock_offset.cpp src/nde/detrend.cpp src/nde/cscan_png.cpp src/nde/fuse.cpp src/nde/image.cpp
          src/nde/logs.cpp src/nde/nde_file.cpp src/nde/options_schema.cpp src/nde/ply_in.cpp src/nde/ply_out.cpp
          src/nde/simulate.cpp
  PUBLIC nde5d::core nde5d::io nde5d::raycast nde5d::kin
  PRIVATE TBB::tbb ZLIB::ZLIB PkgConfig::hdf5 nlohmann_json::nlohmann_json)
nde5d_module(post
  SOURCES src/post/abb_rapid.cpp src/post/common.cpp src/post/fanuc_ls.cpp src/post/kuka_krl.cpp
          src/post/from_path.cpp src/post/options_schema.cpp src/post/program.cpp
          src/post/program_csv.cpp src/post/robodk.cpp
          src/post/urscript.cpp
  PUBLIC nde5d::core nde5d::kin nde5d::motion)
# The viewer's page inlines three.js from Debian's libjs-three (r111, with
# its classic OrbitControls); viewer/ holds the page and its script.
find_file(THREE_JS three.min.js PATHS /usr/share/javascript/three/build NO_DEFAULT_PATH REQUIRED)
find_file(THREE_ORBIT_CONTROLS OrbitControls.js
          PATHS /usr/share/javascript/three/examples/js/controls NO_DEFAULT_PATH REQUIRED)
nde5d_module(viz
  SOURCES src/viz/assets.cpp src/viz/scene_html.cpp
  PUBLIC nde5d::core
  PRIVATE nlohmann_json::nlohmann_json)
set(NDE5D_VIEWER_FILES ${PROJECT_SOURCE_DIR}/viewer/scene.html ${PROJECT_SOURCE_DIR}/viewer/viewer.js
    ${THREE_JS} ${THREE_ORBIT_CONTROLS})
target_compile_definitions(nde5d_viz PRIVATE
  NDE5D_VIEWER_PAGE="${PROJECT_SOURCE_DIR}/viewer/scene.html"
  NDE5D_VIEWER_JS="${PROJECT_SOURCE_DIR}/viewer/viewer.js"
  NDE5D_VIEWER_THREE="${THREE_JS}" NDE5D_VIEWER_CONTROLS="${THREE_ORBIT_CONTROLS}")
set_source_files_properties(src/viz/assets.cpp PROPERTIES OBJECT_DEPENDS "${NDE5D_VIEWER_FILES}")
nde5d_module(pipeline
  SOURCES src/pipeline/certificate_report.cpp src/pipeline/check_stage.cpp src/pipeline/face_region.cpp
          src/pipeline/in_memory.cpp src/pipeline/job.cpp src/pipeline/memory_budget.cpp
          src/pipeline/job_schema.cpp src/pipeline/nde_stage.cpp src/pipeline/order_stage.cpp
          src/pipeline/plan_stage.cpp src/pipeline/reconstruct_stage.cpp src/pipeline/report.cpp
          src/pipeline/robot_stage.cpp src/pipeline/run_stage.cpp src/pipeline/solve_report.cpp
          src/pipeline/report_page.cpp src/pipeline/view_stage.cpp
  PUBLIC nde5d::core nde5d::io nde5d::raycast nde5d::order nde5d::plan nde5d::depth nde5d::recon
         nde5d::kin nde5d::motion nde5d::post nde5d::nde nde5d::viz
  PRIVATE nlohmann_json::nlohmann_json PkgConfig::xxhash)
target_compile_definitions(nde5d_pipeline PRIVATE NDE5D_VERSION="${PROJECT_VERSION}")

# The CLI: one source per subcommand.
add_executable(nde5d
  apps/nde5d/job_flags.cpp
  apps/nde5d/check_command.cpp
  apps/nde5d/fuse_command.cpp
  apps/nde5d/main.cpp
  apps/nde5d/options_command.cpp
  apps/nde5d/order_command.cpp
  apps/nde5d/plan_command.cpp
  apps/nde5d/post_command.cpp
  apps/nde5d/reconstruct_command.cpp
  apps/nde5d/solve_command.cpp
  apps/nde5d/tsp_command.cpp
  apps/nde5d/view_command.cpp
)
target_link_libraries(nde5d PRIVATE nde5d::nde5d CLI11::CLI11 spdlog::spdlog
                      nlohmann_json::nlohmann_json nde5d_warnings)

if(NDE5D_BUILD_TESTS OR NDE5D_BUILD_BENCH)
  # Shapes built in code, shared by the tests and the benchmarks.
  add_library(nde5d_fixtures STATIC tests/fixtures/shapes.cpp tests/fixtures/cell.cpp)
  target_include_directories(nde5d_fixtures PUBLIC ${PROJECT_SOURCE_DIR}/tests)
  target_link_libraries(nde5d_fixtures PUBLIC nde5d::core PRIVATE nde5d_warnings)
  # The seeded reconstruction scenes (issue 11): parts, fixtures, views, rendered frames.
  add_library(nde5d_scenes STATIC tests/fixtures/scenes.cpp)
  target_link_libraries(nde5d_scenes PUBLIC nde5d_fixtures nde5d::depth nde5d::raycast
                        PRIVATE nde5d::io nde5d_warnings)
  # Scoring a reconstruction of a family scene against its part.
  add_library(nde5d_scene_score STATIC tests/fixtures/scene_score.cpp)
  target_link_libraries(nde5d_scene_score PUBLIC nde5d_scenes nde5d::recon PRIVATE nde5d_warnings)
endif()
if(NDE5D_BUILD_PYTHON)
  add_subdirectory(python)
endif()
if(NDE5D_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(NDE5D_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(NDE5D_FUZZ)
  add_subdirectory(fuzz)
endif()
