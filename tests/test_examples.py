"""The README's Python example runs and shows a dynamically consistent projection."""
import re
import subprocess
import sys
from pathlib import Path

import multicontact

ROOT = Path(__file__).resolve().parents[1]


def test_quickstart_example():
    env = {"PYTHONPATH": str(Path(multicontact.__file__).resolve().parents[1]), "PATH": "/usr/bin:/bin"}
    r = subprocess.run([sys.executable, str(ROOT / "examples" / "quickstart.py")], capture_output=True,
                       text=True, timeout=120, env=env)
    assert r.returncode == 0, r.stderr
    assert "status       : OK" in r.stdout
    consistency = float(re.search(r"J_c A\^-1 N_c\^T max \|\.\| = (\S+)", r.stdout).group(1))
    assert consistency < 1e-12
