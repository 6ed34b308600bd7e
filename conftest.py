"""Shared pytest configuration (tests, doctests and notebooks): offline models, one thread,
a temporary embedding cache, hypothesis profiles."""

from __future__ import annotations

import os

os.environ.setdefault("HF_HUB_OFFLINE", "1")
os.environ.setdefault("TRANSFORMERS_OFFLINE", "1")
os.environ.setdefault("TOKENIZERS_PARALLELISM", "false")
os.environ.setdefault("OMP_NUM_THREADS", "1")

# Embedding caches of the tests (and of the notebooks they execute) go to a fresh
# temporary folder, never to the user's ~/.cache/ltlaux.
import atexit  # noqa: E402
import shutil  # noqa: E402
import tempfile  # noqa: E402

if "LTLAUX_CACHE" not in os.environ:
    _cache = tempfile.mkdtemp(prefix="ltlaux-test-cache-")
    os.environ["LTLAUX_CACHE"] = _cache
    atexit.register(shutil.rmtree, _cache, ignore_errors=True)

from hypothesis import HealthCheck, settings  # noqa: E402

# "ci" is the default profile of make test; "slow" runs many more cases.
settings.register_profile(
    "ci", deadline=None, suppress_health_check=[HealthCheck.too_slow], derandomize=False
)
settings.register_profile(
    "slow", deadline=None, max_examples=5000, suppress_health_check=[HealthCheck.too_slow]
)
settings.register_profile("dev", deadline=None, max_examples=20)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))
