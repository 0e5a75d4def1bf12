#pragma once
// Private to viz: the viewer's page, its script and three.js, built into
// the library (assets.cpp) so that the page needs nothing at run time.

#include <string_view>

namespace nde5d::viz {

std::string_view page_template();  ///< viewer/scene.html
std::string_view viewer_js();      ///< viewer/viewer.js
std::string_view three_js();       ///< Debian's libjs-three: three.min.js
std::string_view orbit_controls_js();

}  // namespace nde5d::viz
