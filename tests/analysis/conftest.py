"""Make the reference systems of this folder importable as ``analysis_systems``."""
import os
import sys

sys.path.insert(0, os.path.dirname(__file__))
