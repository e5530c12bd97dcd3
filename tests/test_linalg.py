"""The damped inverse of section 2.4 (cpp/src/linalg.cpp) against the full eigen-decomposition
it replaces, on random matrices: clustered eigenvalues, exactly and nearly duplicated rows,
eigenvalues on both sides of the tolerance and very close to it, 1-48 rows, every path (few
small or few large eigenvalues, balanced, rows merged), and continuity through the merge of
identical rows; no heap allocation on any path. tests/cpp/test_linalg.cpp, compiled here
against linalg.cpp alone."""
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
BUILD = ROOT / "build" / "test-linalg"


def eigen_include():
    for p in sys.path:
        inc = Path(p) / "cmeel.prefix" / "include" / "eigen3"
        if (inc / "Eigen").is_dir():
            return inc
    pytest.fail("Eigen (cmeel-eigen) not found on sys.path")


@pytest.fixture(scope="module")
def test_binary():
    cxx = os.environ.get("CXX") or shutil.which("c++") or shutil.which("g++")
    assert cxx, "a C++ compiler is needed for the C++ tests"
    BUILD.mkdir(parents=True, exist_ok=True)
    exe = BUILD / "test_linalg"
    cmd = [cxx, "-O2", "-std=c++17", f"-I{ROOT / 'cpp' / 'include'}", f"-I{ROOT / 'tests' / 'cpp'}", "-isystem", str(eigen_include()),
           str(ROOT / "tests" / "cpp" / "test_linalg.cpp"), str(ROOT / "cpp" / "src" / "linalg.cpp"), "-o", str(exe)]
    r = subprocess.run(cmd, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr[-4000:]
    return exe


def test_damped_inverse_equals_full_decomposition(test_binary):
    r = subprocess.run([str(test_binary)], capture_output=True, text=True)
    print(r.stdout)
    assert r.returncode == 0 and "OK: damped inverse equals the full eigen-decomposition's" in r.stdout, r.stdout
    families = [l for l in r.stdout.splitlines() if " cases: " in l]
    assert len(families) == 9 and all(" 144 cases" in l for l in families)
    # spectra split near t: the 3-8-row subspace path takes some of them only with more than four
    # orthogonal-iteration steps (6 of the 18 with eight, 1 with four)
    taken = [int(l.split(": ")[1].split(" of ")[0]) for l in r.stdout.splitlines()
             if l.startswith("split near t, 3-8 rows:")]
    assert taken and taken[0] >= 5, r.stdout
    # the kept eigenvalues spread over 10 t - 1e4 t: all on the subspace path, at rounding in the
    # large directions
    wide = [l for l in r.stdout.splitlines() if l.startswith("wide kept spread, 3-8 rows:")]
    assert wide and wide[0].split(": ")[1].startswith("60 of 60 cases"), r.stdout
    assert float(wide[0].rsplit(" ", 1)[1]) <= 1e-12, r.stdout
    # a kept eigenvalue below t (the rows that pass the Cholesky span it): every result within the
    # bound (above); the 3-8-row subspace path takes only those whose row below t failed the Cholesky
    # (24 of 61: a normal split; taking the others would need f of the kept Ritz values), the
    # hand-built 6-row case (rank 3 of its 4 kept rows) on the eigen path
    below = [l for l in r.stdout.splitlines() if l.startswith("kept eigenvalue below t, 3-8 rows:")]
    assert below and 20 <= int(below[0].split(": ")[1].split(" of ")[0]) <= 30, r.stdout
    assert "kept eigenvalue below t, the 6-row case: eigen path, rank 3 of 4 kept rows" in r.stdout
    # every kept eigenvalue just above t: 1 / trace(K^-1) < t, the subspace path takes them through the
    # exact test (K - t I positive definite): 49 of 60 (11 without it)
    above = [l for l in r.stdout.splitlines() if l.startswith("kept eigenvalues just above t, 3-8 rows:")]
    assert above and int(above[0].split(": ")[1].split(" of ")[0]) >= 40, r.stdout
    assert "continuity through the merge" in r.stdout
    assert "every path (17 matrices, 3 times): 0 heap allocations" in r.stdout
