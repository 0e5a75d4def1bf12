// The viewer's files, embedded with the assembler's .incbin: the paths come
// from CMake (NDE5D_VIEWER_*), and each file is a rebuild dependency.

#include "assets.hpp"

#define NDE5D_EMBED(name, file)                                                                    \
  asm(".section .rodata\n.balign 16\n.global nde5d_" #name "_begin\nnde5d_" #name                  \
      "_begin:\n.incbin \"" file "\"\n.global nde5d_" #name "_end\nnde5d_" #name                   \
      "_end:\n"                                                                                    \
      ".byte 0\n.previous\n");                                                                     \
  extern "C" const char nde5d_##name##_begin[], nde5d_##name##_end[];                              \
  std::string_view nde5d_##name() {                                                                \
    return {nde5d_##name##_begin, static_cast<size_t>(nde5d_##name##_end - nde5d_##name##_begin)}; \
  }

namespace {
NDE5D_EMBED(page, NDE5D_VIEWER_PAGE)
NDE5D_EMBED(viewer, NDE5D_VIEWER_JS)
NDE5D_EMBED(three, NDE5D_VIEWER_THREE)
NDE5D_EMBED(controls, NDE5D_VIEWER_CONTROLS)
}  // namespace

namespace nde5d::viz {

std::string_view page_template() { return nde5d_page(); }
std::string_view viewer_js() { return nde5d_viewer(); }
std::string_view three_js() { return nde5d_three(); }
std::string_view orbit_controls_js() { return nde5d_controls(); }

}  // namespace nde5d::viz
