// Compiled into every executable that links nde5d::recon (an INTERFACE
// source, see CMakeLists.txt): Open3D parallelises with OpenMP, whose
// threads spin at every barrier by default, while nde5d's own loops run on
// TBB's threads. On a 2-core machine the spinning starves the other pool:
// the surface stage of one family scene took 21 s spinning and 3.5 s with
// passive waiting. libgomp reads OMP_WAIT_POLICY in its own constructor,
// before main and before any constructor of ours, so the default is set
// from .preinit_array, which runs first. A policy the user set is kept.

#include <cstdlib>

namespace {

void passive_openmp_by_default(int, char**, char**) { setenv("OMP_WAIT_POLICY", "PASSIVE", 0); }

[[gnu::section(".preinit_array"),
  gnu::used]] void (*const preinit_entry)(int, char**, char**) = &passive_openmp_by_default;

}  // namespace
