"""Collisions as they happen: mesh zones, and the arm's own links against the zones and each other.

Contract: this package holds what needs a collision library or an arm's
geometry beyond its kinematics, at the geometry stage (it imports
:mod:`robtest.shapes`, :mod:`robtest.geometry` and :mod:`robtest.arm`, never
the scene, the graph or a later stage):

- :mod:`.meshes`: the ``mesh`` zone kind's file decoding (trimesh) and exact
  segment tests (coal), named by the kind's record (:mod:`robtest.shapes.mesh`)
  and imported on first use: a scene without meshes never loads them;
- :mod:`.links`: the arm's links as capsules (from the OPW lengths, radii by
  default or from the scene) and their positions for joint vectors;
- :mod:`.sweep`: deciding, with a guarantee, that a move's links stay clear
  of every zone and of each other (the arm moves continuously: the travel of
  every link point between two checked poses is bounded and the test is made
  with the zones grown by that bound, refined where it fails);
- :mod:`.arcs`: the check applied to the configuration graph's node arcs.
"""
