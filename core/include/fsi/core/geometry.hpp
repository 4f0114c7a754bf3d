#pragma once
// Particle generation from simple geometry: lattices filling rectangles and polygons at a
// spacing dx, and layers of wall (ghost) particles around a rectangular tank.
// Lattice points are cell-centred: a rectangle [x0, x1] x [y0, y1] filled at dx gets points
// x0 + (i + 1/2) dx, so that a body of width W holds exactly round(W / dx) particles across it
// and two bodies that touch do not share particles.

#include "fsi/core/types.hpp"

#include <span>
#include <vector>

namespace fsi::core {

// Points of the cell-centred lattice of spacing dx inside [lower, upper], first axis varying
// fastest. Throws ConfigError when dx <= 0 or the box is smaller than dx in any direction.
// Along an axis of width W the lattice has round(W / dx) points.
std::vector<Vec> fill_box(const Vec& lower, const Vec& upper, double dx);

// Lattice points (same lattice as fill_box over the polygon's bounding box, anchored at
// `anchor`: points anchor + (i + 1/2) dx) strictly inside a simple polygon (2D only; a 3D
// build throws ConfigError). Vertices in order, either orientation; points within 1e-9 dx of
// an edge count as outside. With anchor = the lower corner of a rectangle, filling the
// rectangle as a polygon gives the same points as fill_box.
std::vector<Vec> fill_polygon(std::span<const Vec> vertices, double dx, const Vec& anchor);

// Ghost particles of a rectangular tank whose fluid region is [inner_lower, inner_upper]:
// `layers` layers of spacing dx outside the left, right and bottom walls (and the top wall
// if closed_top), including the corners. Lattice aligned with fill_box(inner_lower, ...):
// fluid and wall points together form one gap-free lattice with no point shared. With an open
// top (along kVertical) the side walls end at inner_upper's height.
std::vector<Vec> tank_wall_layers(const Vec& inner_lower, const Vec& inner_upper, double dx,
                                  int layers, bool closed_top);

// Remove from `points` those closer than `tolerance` (strict, as in the neighbour search) to
// any point of `other` (used to carve fluid out of a solid region, or a solid out of a wall).
// Order of the kept points is preserved. tolerance = 0 removes nothing.
std::vector<Vec> remove_overlapping(std::span<const Vec> points, std::span<const Vec> other,
                                    double tolerance);

// Points of `points` that lie inside the box [lower, upper] (inclusive).
std::vector<Index> select_in_box(std::span<const Vec> points, const Vec& lower, const Vec& upper);

} // namespace fsi::core
