"""Plane and box geometry shared by the environment, the simple model and the controller.

Bottom floor: imports numpy and scipy only, never another ``pushrec_cosim`` module.

* :mod:`.polygon`: 2-D convex polygons (area, hull, half-planes, clipping, insetting,
  distance, centroid, convex difference).
* :mod:`.solid`: boxes in space (corners, the footprint of a box's slab on a plane, box
  overlap by separating axes).
* :mod:`.plane`: points of a plane given by a frame (origin, rotation ``(t1 t2 n)``) in
  world and in plane coordinates; :class:`~.plane.PlanarPolygon`, the world view of a
  polygon in such a plane (environment patches, simple-model contacts).
"""

from pushrec_cosim.geometry.plane import PlanarPolygon, plane_to_world, world_to_plane
from pushrec_cosim.geometry.polygon import (
    clip_by_halfplane,
    clip_by_halfplanes,
    clip_by_polygon,
    contains_point,
    contains_polygon,
    convex_hull,
    counterclockwise,
    drop_collinear_vertices,
    halfplane_intersection,
    halfplanes_of_polygon,
    inset_halfplanes,
    inset_rectangle,
    point_polygon_distance,
    polygon_centroid,
    signed_area,
    sort_counterclockwise,
    subtract_convex,
)

__all__ = [
    "PlanarPolygon", "clip_by_halfplane", "clip_by_halfplanes", "clip_by_polygon",
    "contains_point", "contains_polygon", "convex_hull", "counterclockwise",
    "drop_collinear_vertices", "halfplane_intersection", "halfplanes_of_polygon",
    "inset_halfplanes", "inset_rectangle",
    "plane_to_world", "point_polygon_distance", "polygon_centroid", "signed_area",
    "sort_counterclockwise", "subtract_convex", "world_to_plane",
]
