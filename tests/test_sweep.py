"""Sweeps: resumable CSV, errors recorded, process-pool execution."""
import math

from periodic_ocp.studies.sweep import read_rows, run_sweep


def square(p):
    if p["x"] == 3:
        raise ValueError("bad point")
    return {"y": p["x"] ** 2, "s": math.sin(p["x"])}


def test_sweep_resumes_and_records_errors(tmp_path):
    f = tmp_path / "s.csv"
    pts = [{"x": float(i)} for i in range(5)]
    run_sweep(pts[:2], square, f, log=lambda m: None)
    calls = []

    def counting(p):
        calls.append(p["x"])
        return square(p)

    rows = run_sweep(pts, counting, f, log=lambda m: None)
    assert calls == [2.0, 3.0, 4.0]          # the first two were read back, not recomputed
    assert [r["y"] for r in rows if r.get("error", "") == ""] == [0.0, 1.0, 4.0, 16.0]
    assert "bad point" in rows[3]["error"]
    assert len(read_rows(f)) == 5


def test_sweep_in_a_process_pool(tmp_path):
    rows = run_sweep([{"x": float(i)} for i in (4, 5, 6)], square, tmp_path / "p.csv", workers=2, log=lambda m: None)
    assert [r["y"] for r in rows] == [16.0, 25.0, 36.0]


def test_new_result_keys_widen_the_file(tmp_path):
    f = tmp_path / "w.csv"
    run_sweep([{"x": 1.0}], lambda p: {"y": 1.0}, f, log=lambda m: None)
    rows = run_sweep([{"x": 1.0}, {"x": 2.0}], lambda p: {"y": 2.0, "z": 5.0}, f, log=lambda m: None)
    assert rows[1]["z"] == 5.0 and rows[0]["y"] == 1.0


def _half_fails(p):
    if p["x"] == 2:
        raise RuntimeError("no periodic orbit")
    return {"y": 2.0 * p["x"]}


def test_a_failed_point_is_an_error_row_and_counted_in_the_last_line(tmp_path):
    lines = []
    rows = run_sweep([{"x": 1}, {"x": 2}, {"x": 3}], _half_fails, tmp_path / "s.csv", workers=1, log=lines.append)
    assert [r["error"] != "" for r in rows] == [False, True, False]
    assert "no periodic orbit" in rows[1]["error"] and float(rows[2]["y"]) == 6.0
    assert lines[-1].endswith("1 of 3 points FAILED (their rows carry the error)")
