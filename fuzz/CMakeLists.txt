# libFuzzer targets for nde5d's readers (docs/fuzzing.md), built only with
# -DNDE5D_FUZZ=ON and clang; the top-level CMakeLists.txt instruments every
# object. scripts/fuzz builds and runs them.

# nde5d_fuzz(NAME LIBS...): fuzz_NAME from NAME.cpp, linked with the libFuzzer
# driver and only the modules it reads with.
function(nde5d_fuzz name)
  add_executable(fuzz_${name} ${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE ${ARGN})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined)
endfunction()

nde5d_fuzz(mesh_ply nde5d::io)
nde5d_fuzz(mesh_obj nde5d::io)
nde5d_fuzz(mesh_stl nde5d::io)
nde5d_fuzz(mesh_off nde5d::io)
nde5d_fuzz(toolpath_csv nde5d::io)
nde5d_fuzz(toolpath_npy nde5d::io)
nde5d_fuzz(depth_png nde5d::io)
nde5d_fuzz(intrinsics nde5d::io)
nde5d_fuzz(capture_yaml nde5d::io)
nde5d_fuzz(tsplib nde5d::order)
nde5d_fuzz(robot_yaml nde5d::kin)
nde5d_fuzz(urdf nde5d::kin)
nde5d_fuzz(pose_log nde5d::nde)
nde5d_fuzz(readings nde5d::nde)
nde5d_fuzz(npy nde5d::nde)
foreach(format fanuc_ls kuka_krl abb_rapid urscript robodk csv)
  nde5d_fuzz(program_${format} nde5d::post)
endforeach()
nde5d_fuzz(yaml_tree nde5d::core)
nde5d_fuzz(job_yaml nde5d::pipeline)
