import os
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
# Running from a checkout without `pip install -e .` still finds the package.
if str(ROOT / "src") not in sys.path:
    sys.path.insert(0, str(ROOT / "src"))
os.environ.setdefault("MPLBACKEND", "Agg")
