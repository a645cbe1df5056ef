"""Run pytest for ctest (tests/CMakeLists.txt): python run_pytest.py ARGS...

Exit 77 (ctest: skipped) with a message when pytest is not installed for this
interpreter; pytest's exit 5 (no tests collected) is a failure, not silence.
"""
import os
import sys

# This file sits beside the source package python/somac, which has no
# extension module: import the built one (PYTHONPATH) instead.
here = os.path.dirname(os.path.abspath(__file__))
sys.path[:] = [p for p in sys.path if os.path.abspath(p or ".") != here]

try:
    import pytest
except ImportError:
    print("skipped: pytest is not installed for %s (apt-get install python3-pytest)"
          % sys.executable)
    sys.exit(77)

rc = int(pytest.main(["-q", "-p", "no:cacheprovider", *sys.argv[1:]]))
if rc == 5:
    print("error: pytest collected no tests")
    sys.exit(1)
sys.exit(rc)
