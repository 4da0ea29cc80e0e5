"""The documentation builds warning-free (sphinx -W) from the source tree: API pages from the
numpydoc docstrings, the reference generated from the readers, the gallery figures made by running
the examples (small grids).  Slow: a few minutes on two cores."""
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.slow
def test_docs_build_warning_free(tmp_path):
    pytest.importorskip("sphinx")
    pytest.importorskip("numpydoc")
    pytest.importorskip("pydata_sphinx_theme")
    env = dict(os.environ, OMP_NUM_THREADS="1", PERIODIC_OCP_COMPILE="0", MPLBACKEND="Agg")
    r = subprocess.run([sys.executable, "-m", "sphinx", "-W", "--keep-going", "-q", "-b", "html",
                        "-d", str(tmp_path / "doctrees"), str(ROOT / "docs"), str(tmp_path / "html")],
                       capture_output=True, text=True, env=env, timeout=600)
    assert r.returncode == 0, r.stderr[-3000:]
    html = tmp_path / "html"
    ref = (html / "_generated" / "problem_files.html").read_text()
    assert "flight.mu" in ref and "cases.&lt;name&gt;.method" in ref
    for fig in ("isolator", "baseline_rotor", "ocp", "sweep_pool", "sweep_dask"):
        assert (html / "_images" / f"{fig}.png").stat().st_size > 5_000, fig
    assert (html / "_generated" / "api" / "periodic_ocp.solve.html").exists()
