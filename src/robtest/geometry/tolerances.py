"""Every numerical tolerance of the geometry, in one place.

Contract: the tests are exact in real arithmetic; these tolerances only
decide when a closed form's denominator is too small to divide by (a segment
parallel to a box face or to an axis, or of zero length). They never inflate a
zone: the branch taken for a "parallel" segment is itself exact.
"""

#: ``|d1 x d2|^2 <= PARALLEL_RELATIVE * |d1|^2 |d2|^2`` treats two directions
#: as parallel (the sine of the angle below ~1e-6).
PARALLEL_RELATIVE = 1e-12

#: Bisection steps for the one convex minimisation without a closed form (a
#: segment near a cylinder's rim): t is then known to 2**-60 of its interval.
BISECTION_STEPS = 60
