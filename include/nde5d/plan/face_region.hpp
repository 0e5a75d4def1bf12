#pragma once
// A region drawn on the part as a mesh of its own: which of the part's
// faces it covers.

#include <vector>

#include "nde5d/core/mesh.hpp"

namespace nde5d::plan {

/// Per face of `part`, whether its centroid lies over `region` (a patch cut
/// from the part, or a CAD face over a scanned part) within `tolerance_m`:
/// its closest point on the region is within the tolerance and not on the
/// region's border (there the centroid lies beside the region, not over
/// it: the neighbours of the faces a patch was cut from). Whole faces are
/// in or out, as the faces a patch was cut from are.
std::vector<char> faces_near(const Mesh& part, const Mesh& region, double tolerance_m);

}  // namespace nde5d::plan
