"""Explicit per-node derivatives and their compiled form against CasADi's AD of the NLP graph."""
import casadi as ca
import numpy as np
import pytest

from periodic_ocp.core import CollocationGrid, HarmonicControl, IpoptOptions, Parameter, PeriodicOCP
from periodic_ocp.core import compiled as cmp
from periodic_ocp.core.node_derivatives import node_block_functions

K, C = 2.0, 0.3


def problem(n_elements=12):
    """x'' + C x' + K (1 + u + 0.1 x²) x = p0 cos t; u = 1,2/rev harmonic control within ±0.5,
    a path constraint on x, a trim-like equation nonlinear in the 1/rev harmonics and p."""
    t, x, xd, u, p = ca.SX.sym("t"), ca.SX.sym("x", 2), ca.SX.sym("xd", 2), ca.SX.sym("u", 1), ca.SX.sym("p", 2)
    k = K * (1 + u[0] + 0.1 * x[0] ** 2)
    r = ca.vertcat(xd[0] - x[1], xd[1] + C * x[1] + k * x[0] - p[0] * ca.cos(t) - p[1])
    y = ca.vertcat(x[0], k * x[0] + C * x[1] * ca.sin(x[0]))
    R = ca.Function("r", [t, x, xd, u, p], [r])
    Y = ca.Function("y", [t, x, xd, u, p], [y])
    ocp = PeriodicOCP(CollocationGrid(n_elements, 3, "legendre"), 2, R, outputs=Y, output_names=["x", "F"],
                      controls=[HarmonicControl("u", [1, 2], -0.5, 0.5)],
                      params=[Parameter("p", 2, [0.5, -1.0], [2.0, 1.0], [1.0, 0.0])])
    ocp.add_harmonics("h", [0, 1, 2], outputs=["F"])
    ocp.add_path_constraint("xmax", ca.Function("g", [t, x, xd, u, p], [x[0] ** 2]), -np.inf, 4.0)
    ocp.add_constraint("level", lambda s: s.coef["h"][0, 1] ** 2 + s.coef["h"][0, 2] ** 2 + s.p["p"][0] ** 2, 1.5, 1.5)
    ocp.set_objective(lambda s: ca.sumsqr(s.coef["h"][0, 3:5]) + 0.1 * ca.sumsqr(s.c["u"]) + s.p["p"][1] ** 2)
    return ocp


@pytest.mark.parametrize("lift", [False, True])
def test_explicit_jacobian_and_hessian_equal_graph_ad(lift):
    """Node inputs a selection of w (x' lifted) or a linear map of it (x' the collocation derivative)."""
    ocp = problem()
    ocp.lift_derivatives = lift
    ocp.build()
    b = ocp._built
    nlp = b.nlp
    d = b.node_call.derivatives(nlp, compiled=False)
    w, p = nlp["x"], nlp["p"]
    lam_f, lam_g = ca.MX.sym("lf"), ca.MX.sym("lg", nlp["g"].numel())
    J_ref = ca.Function("J", [w, p], [ca.jacobian(nlp["g"], w)])
    H_ref = ca.Function("H", [w, p, lam_f, lam_g],
                        [ca.triu(ca.hessian(lam_f * nlp["f"] + ca.dot(lam_g, nlp["g"]), w)[0])])
    rng = np.random.default_rng(1)
    for _ in range(3):
        wv = rng.standard_normal(w.numel())
        pv = rng.uniform(0.5, 1.5, p.numel())
        lg = rng.standard_normal(lam_g.numel())
        g, J = d["jac_g"](wv, pv)
        np.testing.assert_allclose(np.array(J.full()), np.array(J_ref(wv, pv).full()), rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(np.array(g).ravel(), np.array(ca.Function("g", [w, p], [nlp["g"]])(wv, pv)).ravel(),
                                   rtol=1e-12, atol=1e-12)
        H = d["hess_lag"](wv, pv, 0.7, lg)
        np.testing.assert_allclose(np.array(H.full()), np.array(H_ref(wv, pv, 0.7, lg).full()), rtol=1e-11, atol=1e-11)


def test_solution_and_iterations_same_for_graph_and_node_derivatives():
    sols = {}
    for mode in ("graph", "nodes"):
        sols[mode] = problem().solve(options=IpoptOptions(expand=False, derivatives=mode))
    a, b = sols["graph"], sols["nodes"]
    assert a.stats.iterations == b.stats.iterations
    np.testing.assert_allclose(b.objective, a.objective, rtol=1e-9)
    np.testing.assert_allclose(b.controls["u"], a.controls["u"], atol=1e-8)


def test_lifted_and_substituted_state_derivatives_give_the_same_optimum():
    """The two transcriptions of x' describe the same collocation polynomial: the same optimum, and
    the lift carries 2 × (n_x · N d) more variables and rows."""
    sols, sizes = {}, {}
    for lift in (False, True):
        ocp = problem()
        ocp.lift_derivatives = lift
        sols[lift] = ocp.solve(options=IpoptOptions(expand=False, derivatives="nodes"))
        sizes[lift] = (ocp._built.lbx.size, ocp._built.lbg.size)
    np.testing.assert_allclose(sols[False].objective, sols[True].objective, rtol=1e-9)
    np.testing.assert_allclose(sols[False].controls["u"], sols[True].controls["u"], atol=1e-8)
    n = 2 * 12 * 3
    assert (sizes[True][0] - sizes[False][0], sizes[True][1] - sizes[False][1]) == (n, n)


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("PERIODIC_OCP_CACHE", str(tmp_path))
    return tmp_path


def small_blocks():
    return node_block_functions(problem()._node_function())


@pytest.mark.skipif(not cmp.compiler_available(), reason="no C compiler")
def test_compiled_functions_equal_vm_and_hit_the_cache(cache):
    blocks = small_blocks()
    fns = [blocks[k] for k in ("node", "node_jac", "node_hess")]
    out, info = cmp.compile_functions(fns, flags="-O1")
    assert info.compiled and not info.cache_hit and info.compile_time_s > 0
    assert info.library.startswith(str(cache))
    rng = np.random.default_rng(2)
    for f in fns:
        for _ in range(5):
            args = [rng.standard_normal(f.size_in(i)) for i in range(f.n_in())]
            for a, b in zip(f.call(args), out[f.name()].call(args)):
                np.testing.assert_allclose(np.array(b).ravel(), np.array(a).ravel(), rtol=1e-12, atol=1e-12)
    again, info2 = cmp.compile_functions(fns, flags="-O1")
    assert info2.compiled and info2.cache_hit and info2.compile_time_s == 0.0
    assert info2.library == info.library
    _, info3 = cmp.compile_functions(fns, flags="-O0")  # other flags: another library
    assert not info3.cache_hit and info3.library != info.library


@pytest.mark.skipif(not cmp.compiler_available(), reason="no C compiler")
def test_compiled_solve_equals_vm_solve(cache):
    ref = problem().solve(options=IpoptOptions(expand=False, derivatives="nodes"))
    ocp = problem()
    sol = ocp.solve(options=IpoptOptions(expand=False, derivatives="compiled", compile_flags="-O0"))
    assert ocp._built.solver.compile_info.compiled
    assert sol.stats.iterations == ref.stats.iterations
    np.testing.assert_allclose(sol.objective, ref.objective, rtol=1e-10)


def test_fallback_to_vm_without_compiler(cache, monkeypatch):
    monkeypatch.setattr(cmp, "compiler", lambda: None)
    out, info = cmp.compile_functions([small_blocks()["node"]])
    assert out is None and not info.compiled and "no C compiler" in info.reason
    ref = problem().solve(options=IpoptOptions(expand=False, derivatives="nodes"))
    ocp = problem()
    sol = ocp.solve(options=IpoptOptions(expand=False, derivatives="compiled"))
    assert not ocp._built.solver.compile_info.compiled
    np.testing.assert_allclose(sol.objective, ref.objective, rtol=1e-12)


def test_fallback_to_vm_when_compilation_fails(cache, monkeypatch):
    monkeypatch.setenv("CC", "false")  # a "compiler" that always fails
    out, info = cmp.compile_functions([small_blocks()["node"]])
    assert out is None and not info.compiled and info.reason.startswith("compilation failed")
    assert not list(cache.glob("*.so"))


def test_auto_is_the_vm_in_tests_and_bad_mode_is_rejected():
    ocp = problem()
    ocp.solve(options=IpoptOptions(expand=False))  # derivatives="auto"; PERIODIC_OCP_COMPILE=0 here
    assert ocp._built.solver.compile_info is None
    with pytest.raises(ValueError, match="derivatives"):
        IpoptOptions(derivatives="jit")


@pytest.mark.skipif(not cmp.compiler_available(), reason="no C compiler")
def test_auto_compiles_in_the_background_and_switches_when_ready(cache, monkeypatch):
    import time

    monkeypatch.setenv("PERIODIC_OCP_COMPILE", "1")
    opts = IpoptOptions(expand=False, compile_flags="-O0")
    ocp = problem()
    first = ocp.solve(options=opts)
    solver = ocp._built.solver
    info = solver.compile_info
    assert info.pending and not info.compiled  # this solve ran in the virtual machine
    t0 = time.monotonic()
    lib = cache / info.library.split("/")[-1]
    while not (lib.exists() and not lib.with_suffix(".lock").exists()) and time.monotonic() - t0 < 60:
        time.sleep(0.2)
    second = ocp.solve(options=opts)
    assert solver.compile_info.compiled and solver.compile_info.cache_hit
    np.testing.assert_allclose(second.objective, first.objective, rtol=1e-10)
    assert not list(cache.glob("*.lock")) and not list(cache.glob("*.c"))


@pytest.mark.skipif(not cmp.compiler_available(), reason="no C compiler")
def test_one_background_compilation_at_a_time(cache):
    (cache / "periodic_ocp_nodes_other.lock").write_text("")  # another model is being compiled
    out, info = cmp.compile_functions([small_blocks()["node"]], background=True)
    assert out is None and not info.pending and "another background compilation" in info.reason
    assert not list(cache.glob("*.c"))
