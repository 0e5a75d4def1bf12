#pragma once
// The plane-slicing planner (the thesis' "plane versus mesh edge
// intersection"): rows are the cuts of the mesh by planes normal to the
// approach x axis, spaced by distance on the surface rather than along x, and
// points are spaced by arc length along each cut. On a steep or curved part a
// plain ray grid stretches its spacing by 1/cos(slope); slices do not, nor
// does a ray grid with spacing: surface, which takes its rows from here.

#include <array>
#include <vector>

#include "nde5d/core/mesh.hpp"
#include "nde5d/core/toolpath.hpp"
#include "nde5d/plan/approach.hpp"
#include "nde5d/plan/planner.hpp"
#include "nde5d/raycast/scene.hpp"

namespace nde5d::plan {

/// One approach planned by slicing; appends its waypoints to `out` with
/// `segment`, rows in order, each row's pieces by increasing approach y.
///
/// Region. A point of the mesh is scanned when it lies in the rectangle
/// (|x| <= width/2, |y| <= height/2 in approach coordinates), within
/// max_distance below the approach plane (-max_distance <= z <= 0, as a ray
/// would reach it), on a face whose normal has approach z > 0 (any z != 0
/// with BackFaces::keep; such a waypoint's normal is flipped toward the
/// approach), and is the first surface seen from the approach plane along
/// -z. Visibility is decided per stretch of a cut at most one along-row step
/// long: one occlusion ray from its midpoint toward +z, up to the approach
/// plane. A row therefore ends within a step of an overhang's shadow.
///
/// Planes. Rows start at the region's first x: -width/2, or the polygon's or
/// face set's least x where that is inside (their greatest x ends them, as
/// +width/2 does the rectangle's; no plane when they miss it). The next plane is where the distance
/// on the surface since the previous one reaches the row step: the local
/// rate dx/ds is the length-weighted median over a cut's region of |t.x|
/// (t the unit surface tangent across the row, = sqrt(1 - n_x^2) on a face),
/// clamped to [0.2, 1], measured on a uniform set of fine planes step/8
/// apart (there a face counts as seen when its centroid is) and integrated
/// (trapezoids), so the rows need no sequential recursion and are cut in
/// parallel. A row straddling a kink is off by at most ~step/16 on the
/// surface (the median at one cut, applied as a step, would miss by up to
/// a factor 2 there, and by ~5 % on a cylinder at 60°). A last row at
/// exactly +width/2 is added when the surface distance left after the last
/// regular row exceeds half a step (at that end of the region). `resolution` = {rows, points} gives
/// steps = size / (count - 1); a size of 0 or a count of 1 gives one row at x = 0 or one point at y
/// = 0 of every piece.
///
/// Rows. A cut is split into pieces wherever the region ends (a boundary or
/// hole of the mesh, a face outside the region or the face set, an occluded
/// stretch, the rectangle's y edges, the polygon's edges), each piece
/// starting and ending exactly there. Each piece is resampled from its start at constant
/// 3D arc length (the along-row step); its end point is added when the
/// remainder exceeds half a step.
///
/// Waypoints: kind surface; row = index among the planes that made
/// waypoints; col consecutive within a piece, +2 from one piece to the next
/// (so no scan move crosses a hole); u, v = the surface point's approach x,
/// y; face = the triangle the point lies on; normal and tool frame as in
/// plan_ray_grid (ShadingNormals, or the face, `ray` or `fixed` rotation);
/// position = point - standoff * tool z.
///
/// Stats: rays = cut planes; hits = waypoints; misses = planes that made no
/// waypoint; back_faces = pieces that would have been made on faces facing
/// away (visible ones only, BackFaces::skip); misses_per_row and
/// grazing_hits stay empty and 0.
///
/// `scene` must be built from `mesh`. Options are not validated here
/// (plan_toolpath does); the approach's mode is ignored. Never throws on
/// geometry: an empty cut is a miss.
ApproachStats plan_slices(const Mesh& mesh, const raycast::Scene& scene, const Approach& approach,
                          const PlanOptions& options, int segment, std::vector<Waypoint>& out);

/// As above, building the occlusion scene from `mesh` (for a 1M-triangle
/// mesh a third of the time again: pass the planner's scene when there is one).
ApproachStats plan_slices(const Mesh& mesh, const Approach& approach, const PlanOptions& options,
                          int segment, std::vector<Waypoint>& out);

/// The steps plan_slices spaces by, {between rows, between points along a
/// row}, in metres on the surface: `step`, or size / (count - 1) from
/// `resolution`; 0 for a single row (x = 0) or point (y = 0), as with a size
/// of 0 or a count of 1.
std::array<double, 2> surface_steps(const Approach& approach);

/// The approach-x positions of plan_slices' planes (see "Planes" above), by
/// increasing x: the rows of any planner that spaces rows on the surface
/// (plan_ray_grid_surface). Every plane is returned, also one that cuts
/// nothing; a row step of 0 gives {0}. Same preconditions as plan_slices.
std::vector<double> surface_row_positions(const Mesh& mesh, const raycast::Scene& scene,
                                          const Approach& approach, const PlanOptions& options);

}  // namespace nde5d::plan
