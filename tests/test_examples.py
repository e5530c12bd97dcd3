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


def test_readmes_python_block_runs():
    """The README's "Using it from Python" block runs as written, on its own (a PUMA state, the two
    contacts' readings and commands in the block)."""
    import numpy as np
    text = (ROOT / "README.md").read_text()
    section = text.split("## Using it from Python", 1)[1]
    block = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    env = {}
    exec(compile(block, "README.md (Using it from Python)", "exec"), env)
    assert env["status"] == 0 and env["tau"].shape == (6,) and np.all(np.isfinite(env["tau"]))
    assert env["ctrl"].Jc.shape == (2, 6)
