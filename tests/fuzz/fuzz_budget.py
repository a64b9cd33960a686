"""The fuzz harness's budget: a few examples in ``make test``, many in ``make fuzz``.

``FAIRSPLINE_FUZZ_EXAMPLES`` sets the examples per reader (default 25; CAD readers, each a
child process, get a fifth of it); ``make fuzz`` sets it to 1000.  Seeds are fixed by the
deterministic hypothesis profile of tests/conftest.py, so a failure reproduces.
"""

import os

EXAMPLES = int(os.environ.get("FAIRSPLINE_FUZZ_EXAMPLES", "25"))
CAD_EXAMPLES = max(2, EXAMPLES // 5)
