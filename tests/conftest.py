"""Shared test set-up: the helpers beside the tests (``oracle``) import from any folder.

Hypothesis profiles: ``ROBTEST_HYPOTHESIS_PROFILE=fuzz`` (what ``make fuzz``
sets) runs every property test, the fuzz targets (marker ``fuzz``) among
them, with 10,000 examples each (``ROBTEST_FUZZ_EXAMPLES=N`` for another
budget: ``make fuzz FUZZ_EXAMPLES=500``); without it hypothesis's default
budget applies.
"""

import os
import sys
from pathlib import Path

from hypothesis import HealthCheck, settings

sys.path.insert(0, str(Path(__file__).resolve().parent))

settings.register_profile(
    "fuzz",
    max_examples=int(os.environ.get("ROBTEST_FUZZ_EXAMPLES", "10000")),
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large, HealthCheck.filter_too_much],
)
settings.load_profile(os.environ.get("ROBTEST_HYPOTHESIS_PROFILE", "default"))
