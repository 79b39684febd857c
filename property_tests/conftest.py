"""property_tests/: the helpers of tests/ on `sys.path`, and Hypothesis profiles.

JAX's x64 mode is set by the root conftest.py (`--x64=on|off`, default on).
`LEPP_HYPOTHESIS_PROFILE=mutants` (used by `mutants.py`) switches the
Hypothesis example database off, so that examples found against a mutant
are not replayed against the real tree.
"""

import os
import sys

from hypothesis import settings

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "tests"))
sys.path.insert(0, os.path.dirname(__file__))

settings.register_profile("mutants", database=None)
if os.environ.get("LEPP_HYPOTHESIS_PROFILE"):
    settings.load_profile(os.environ["LEPP_HYPOTHESIS_PROFILE"])
