"""Every numerical tolerance and slack of robtest, named, in one place.

Contract: the geometric tests are exact in real arithmetic; the geometry's
tolerances only decide when a closed form's denominator is too small to
divide by (a segment parallel to a box face or to an axis, or of zero length)
and never inflate a zone: the branch taken for a "parallel" segment is itself
exact. The shapes' minimum sizes say what a scene may call a zone at all.
The search's tolerances say how far apart two costs may be and still
be called equal, and how much a float must improve to count; each is far
above float rounding and far below what a user can see in a cost.
"""

# --- Geometry -----------------------------------------------------------------

#: ``|d1 x d2|^2 <= PARALLEL_RELATIVE * |d1|^2 |d2|^2`` treats two directions
#: as parallel (the sine of the angle below ~1e-6).
PARALLEL_RELATIVE = 1e-12

#: Two segments this close to parallel (``|d1 x d2|^2 <= NEAR_PARALLEL_RELATIVE
#: |d1|^2 |d2|^2``, the sine of the angle below ~1e-3) have ill-conditioned
#: closest points; their distance is taken as the least of the achieved
#: candidates (end points against segments, the interior pair), which is exact.
NEAR_PARALLEL_RELATIVE = 1e-6

#: Bisection steps for the one convex minimisation without a closed form (a
#: segment near a cylinder's rim): t is then known to 2**-60 of its interval.
BISECTION_STEPS = 60

#: An implicit zone's box pre-filter clips segments to the box widened by this
#: fraction of the coordinates' magnitude (plus as many mm), far above float
#: rounding, so that it can only keep too much of a segment, never too little.
BOX_MARGIN_RELATIVE = 1e-9

#: Every coordinate and length of a scene (points, zones, workspace,
#: clearance) is at most this in absolute value: 1 km, far beyond any robot
#: cell, and small enough that squared distances between any two points stay
#: exact to well below a micrometre and every result prints as a JSON number.
MAX_LENGTH_MM = 1e6

#: A quaternion is accepted, then normalised, when its norm is within this of 1.
QUATERNION_NORM_TOLERANCE = 1e-3

# --- Shapes -------------------------------------------------------------------

#: The smallest radius (sphere, cylinder, capsule) a scene may give, in mm.
#: Every size below is refused at load: a micrometre is far below what an arm
#: can place its tool to, and far above the lengths whose squares underflow
#: (below ~1e-154 mm) or vanish beside the coordinates, where the closed forms
#: would let moves through a shape.
MIN_RADIUS_MM = 1e-3

#: The smallest side of a box (``max - min``, or ``size``), in mm.
MIN_BOX_SIDE_MM = 1e-3

#: The shortest axis (``from`` -> ``to``) of a cylinder or a capsule, in mm.
MIN_AXIS_LENGTH_MM = 1e-3

#: The smallest side (``high - low``) of an implicit zone's or workspace's box, in mm.
MIN_IMPLICIT_BOX_SIDE_MM = 1e-3

# --- Search -------------------------------------------------------------------

#: CP-SAT takes integers: costs are scaled to integers at this many cost units,
#: rounded to nearest, so a trajectory of m moves is off by at most
#: ``m * COST_SCALE / 2`` (the field notes found 1e-3 to 1e-4 safe, 1e-1 not).
COST_SCALE = 1e-4

#: Cost units per move within which two costs (or a cost and a bound) agree:
#: the rounding a solver on scaled integer costs may make, with room to spare.
COST_RESOLUTION = 1e-3

#: Local-search moves must improve the cost by more than this (cost units) to
#: be taken, so that float noise cannot make the search cycle.
MIN_GAIN = 1e-9

#: Violation below which a subtour cut is not worth adding to the LP.
CUT_VIOLATION = 1e-6

#: LP value above which an arc counts as used by the LP solution (its support),
#: far above GLOP's primal tolerance.
LP_SUPPORT = 1e-6

#: Slack on the LP's reduced-cost test of an arc, relative to the bound plus an
#: absolute part: GLOP's multipliers are exact only to its own tolerances.
REDUCED_COST_SLACK_RELATIVE = 1e-9
REDUCED_COST_SLACK_ABSOLUTE = 1e-7

#: A column is priced into the LP only when its reduced cost exceeds this
#: fraction of the largest reduced cost in magnitude (at least 1 cost unit).
PRICING_THRESHOLD_RELATIVE = 1e-7
