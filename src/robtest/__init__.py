"""robtest: stress tests for industrial robot arms.

scene -> geometry -> graph -> solve -> emit, and check reads a plan and a log.
"""

__version__ = "0.1.0"

__all__ = ["__version__"]
