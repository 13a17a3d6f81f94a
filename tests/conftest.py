"""pytest configuration for quadarc: hypothesis profiles only.

Choose a profile with the environment variable QUADARC_HYPOTHESIS_PROFILE:
    ci    (default) 60 examples per property, no deadline (the first call may compile caches)
    deep  2000 examples per property, for occasional long runs
"""

import os

from hypothesis import settings

settings.register_profile("ci", max_examples=60, deadline=None)
settings.register_profile("deep", max_examples=2000, deadline=None)
settings.load_profile(os.environ.get("QUADARC_HYPOTHESIS_PROFILE", "ci"))
