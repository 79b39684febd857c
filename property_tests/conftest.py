import os
import sys

# JAX's x64 mode is set by the root conftest.py (`--x64=on|off`, default on).
sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "tests"))
