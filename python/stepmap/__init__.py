"""stepmap: online floor maps and footstep planning for biped robots, from Python.

The C++ library's mapping API (MapBuilder on the Vulkan device or the host reference), its
footstep planner (plan) and its file formats (map_server maps, height maps, calibrations, TRC and
C3D trials, depth images, recordings), on NumPy arrays. A map is an array of shape
(rows, columns) = grid.shape whose row 0 is the lowest y (cell (i, j) is array[j, i]).

Exceptions:
  ValueError     a malformed argument: a NumPy array's dtype, shape or layout (C-contiguous is
                 required), a pose that is not a finite 4x4 rigid transform, a sensor index not
                 set up. Raised before the library sees anything; the maps are unchanged.
  stepmap.Error  (a RuntimeError) what the library reports: a setting or a frame it refuses, a
                 file it cannot read or write, no Vulkan device, a lost device.

MapBuilder's layer properties (heights, occupancy, mosaic, ...) are read-only views of buffers the
builder owns: reading them never copies, and each later update()/fetch() that brings the layer
back overwrites the viewed data in place; numpy.array(builder.heights) keeps a snapshot.
"""
from ._stepmap import *  # noqa: F401,F403 (the module's public names)
from ._stepmap import Error, __version__  # noqa: F401
