"""The tutorial (docs/examples/tutorial_ch8.py, ≤ 10 lines) runs as written and reproduces the Ch. 8
OCP of the shipped problem file; a fast variant runs the same lines on a coarse model."""
import contextlib
import io
import runpy
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
TUTORIAL = ROOT / "docs" / "examples" / "tutorial_ch8.py"
LOAD = 'po.load("problems/ch8_dampers.toml")'


def _run(source: str, monkeypatch) -> tuple[dict, str]:
    monkeypatch.chdir(ROOT)
    ns: dict = {}
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(source, str(TUTORIAL), "exec"), ns)
    return ns, out.getvalue()


def test_tutorial_is_at_most_ten_lines():
    lines = [ln for ln in TUTORIAL.read_text().splitlines() if ln.strip()]
    assert len(lines) <= 10 and LOAD in TUTORIAL.read_text()


def test_tutorial_on_a_coarse_model(monkeypatch):
    src = TUTORIAL.read_text().replace(LOAD, 'po.load("problems/ch8_dampers.toml", '
                                             '{"grid.n_elements": 12, "model.mode_set": "1F/1L"})')
    ns, out = _run(src, monkeypatch)
    ocp, tm = ns["ocp"], ns["tm"]
    # independent checks: the OCP's answer re-solved and shot in time agrees, the limits hold, and it
    # is no worse than the seed's scaled T-matrix controller under the same ±80 % limits
    assert ocp.verification["verified"] and ocp.verification["max_limit_violation"] <= 1e-6
    assert ocp.Jz <= tm.Jz * (1 + 1e-6) and ocp.Jz < 100.0
    psi = np.linspace(0.0, 2 * np.pi, 20001)
    for dev in ("flap_damper", "lag_damper"):     # C(ψ)/C̄ from the reported ΔC_n sin(nψ + φ_n) form
        m = sum(d["amplitude_percent"] / 100 * np.sin(d["harmonic"] * psi + np.radians(d["phase_deg"]))
                for d in ocp.inputs if d["device"] == dev)
        assert np.max(np.abs(m)) <= 0.8 + 1e-5, dev
    assert f"OCP {ocp.Jz:.2f}" in out and len(ocp.inputs) == 4


@pytest.mark.slow
def test_tutorial_reproduces_the_shipped_ch8_ocp(monkeypatch):
    """The shipped file (48 elements, 4F/4L/2T): Jz = 37.18 (OCP), 40.46 (scaled T-matrix), measured
    with the study runner (``run_cases``, the path of ``periodic-ocp run``) on 2026-12-16; the
    answer also passes its independent re-solve/shooting verification."""
    ns, out = _run(TUTORIAL.read_text(), monkeypatch)
    ocp, tm = ns["ocp"], ns["tm"]
    assert ocp.Jz == pytest.approx(37.18, abs=0.01) and tm.Jz == pytest.approx(40.46, abs=0.01)
    assert ocp.verification["verified"] and ocp.Jz < tm.Jz
    assert "Jz: OCP 37.18, T-matrix 40.46 (uncontrolled 100); verified: True" in out
