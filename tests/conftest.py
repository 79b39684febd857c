import os
import sys

import jax

# Tests compare against float64 NumPy references; the library itself never
# turns x64 on (it follows the input dtype).
jax.config.update("jax_enable_x64", True)
sys.path.insert(0, os.path.dirname(__file__))
