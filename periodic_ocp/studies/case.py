"""One :class:`Case` type for every study: a method applied to a set of inputs under limits and weights.

Read from a problem file's ``[cases.NAME]`` table by :meth:`Case.from_table` (keys as documented in
:mod:`periodic_ocp.studies.semi_active`), or made in code by :meth:`Case.make` — both give the same
frozen object with every field present, so a case made by a script can never lack a key the runner
reads.  Fields a model adapter of another kind needs (e.g. the flap rotor's actuator or β weights)
go into ``extra`` (a sorted tuple of (key, value) pairs, part of the fingerprint).
"""
from __future__ import annotations

import hashlib
import json
from dataclasses import asdict, dataclass, field, replace

from ..config import Table

__all__ = ["Case", "METHODS"]

METHODS = ("ocp", "ocp_free", "tmatrix", "tmatrix_scaled", "ga", "fixed")
#: methods of the other kinds' adapters: the isolator's (``passive``, ``ocp_harmonic``) and the
#: rotor's trimmed baseline (``trim``)
OTHER_METHODS = ("passive", "ocp_harmonic", "trim")


@dataclass(frozen=True)
class Case:
    """A study case.

    ``inputs``: ((device, (harmonic, …)), …) in the problem's order; ``limit``: ± damping limit
    (fraction of nominal), ``None`` = unconstrained (every device limit dropped); ``Wu``: input weight
    (Ju = 100 Wu uᵀu, Eq. 3.4); ``delta``/``iterations``: T-matrix perturbation and iterations
    (Eq. 3.3–3.5); ``population``/``generations``/``seed``/``search_bound``: the non-gradient search
    (§3.1.2); ``workers``: processes evaluating each generation of that search (1: one after the other,
    scipy's "immediate" updating; > 1: "deferred" updating, a different equally seeded search — so it
    is part of the fingerprint); ``seed_with``: start of the OCP; ``free_harmonics``: harmonics 1…n of ``ocp_free``;
    ``amplitudes``/``phases``: the seed-form ΔP_n sin(nψ + φ_n) inputs of ``fixed`` [%, deg];
    ``verify``: re-solve and shoot the answer (default: OCP methods).
    """

    name: str
    method: str
    inputs: tuple
    Wu: float = 0.0
    limit: float | None = 0.8
    delta: float = 0.05
    iterations: int = 1
    population: int = 20
    generations: int = 50
    seed: int = 0
    workers: int = 1
    seed_with: str = "baseline"
    free_harmonics: int = 8
    search_bound: float | None = None
    verify: bool | None = None
    amplitudes: tuple = ()
    phases: tuple = ()
    extra: tuple = field(default=())

    def __post_init__(self):
        if self.method not in METHODS + OTHER_METHODS:
            raise ValueError(f"case {self.name!r}: method must be one of {METHODS + OTHER_METHODS}, "
                             f"got {self.method!r}")
        if self.verify is None:
            object.__setattr__(self, "verify", self.method.startswith("ocp"))
        object.__setattr__(self, "inputs", tuple((str(d), tuple(int(n) for n in h)) for d, h in self.inputs))
        object.__setattr__(self, "amplitudes", tuple(float(a) for a in self.amplitudes))
        object.__setattr__(self, "phases", tuple(float(p) for p in self.phases))
        object.__setattr__(self, "extra", tuple(sorted(dict(self.extra).items())))

    # -- construction -------------------------------------------------------------------------
    @classmethod
    def make(cls, method: str, spec: dict, limit: float | None = 0.8, **kw) -> "Case":
        """A case in code: ``Case.make("ocp", {"lag_damper": [2, 3]}, 0.8, Wu=0.1)``."""
        kw.setdefault("name", method)
        return cls(method=method, inputs=tuple((d, tuple(h)) for d, h in spec.items()), limit=limit, **kw)

    @classmethod
    def from_table(cls, name: str, t: Table, devices, limits: dict) -> "Case":
        """A ``[cases.NAME]`` table, validated against the blade's ``devices`` and the problem's
        ``[limits]`` (one-line :class:`~periodic_ocp.config.ConfigError` naming the key)."""
        method = t.str("method", choices=METHODS)
        names = [d.name for d in devices]
        inp = t.table("inputs")
        spec = {}
        for dev in inp.keys():
            if dev not in names:
                raise inp.error(dev, f"unknown device; the blade has {', '.join(names) or 'none'}")
            spec[dev] = inp.ints(dev, min_length=1, ge=1, le=12, unique=True)
        inp.done()
        if not spec:
            raise t.error("inputs", "at least one device input is needed")
        unconstrained = t.bool("unconstrained", False)
        if unconstrained and method in ("tmatrix_scaled", "ga", "ocp_free"):
            raise t.error("unconstrained", f"method {method!r} needs device limits")
        limit = t.float("limit", limits["damping"], gt=0.0, le=1.0)
        kw = dict(Wu=t.float("Wu", 0.0, ge=0.0), delta=t.float("delta", 0.05, gt=0.0, le=0.5),
                  iterations=t.int("iterations", 1, ge=1, le=20), population=t.int("population", 20, ge=4, le=200),
                  generations=t.int("generations", 50, ge=1, le=500), seed=t.int("seed", 0, ge=0),
                  workers=t.int("workers", 1, ge=1, le=64),
                  seed_with=t.str("seed_with", "baseline", choices=("baseline", "tmatrix_scaled")),
                  free_harmonics=t.int("free_harmonics", 8, ge=1, le=16),
                  search_bound=t.float("search_bound", None, gt=0.0, le=5.0),
                  verify=t.bool("verify", method.startswith("ocp")))
        if method == "fixed":
            if len(spec) != 1:
                raise t.error("inputs", "method 'fixed' takes one device")
            n = len(next(iter(spec.values())))
            kw["amplitudes"] = t.floats("amplitudes_percent", length=n, ge=0.0, le=300.0)
            kw["phases"] = t.floats("phases_deg", length=n)
        t.done()
        return cls.make(method, spec, None if unconstrained else limit, name=name, **kw)

    def replace(self, **changes) -> "Case":
        return replace(self, **changes)

    # -- views --------------------------------------------------------------------------------
    @property
    def spec(self) -> dict:
        """{device: [harmonics]}."""
        return {d: list(h) for d, h in self.inputs}

    @property
    def unconstrained(self) -> bool:
        return self.limit is None

    def option(self, key: str, default=None):
        """An adapter-specific field from ``extra``."""
        return dict(self.extra).get(key, default)

    def to_dict(self) -> dict:
        d = asdict(self)
        d["inputs"] = self.spec
        d["extra"] = dict(self.extra)
        return d

    @property
    def fingerprint(self) -> str:
        """SHA-1 of every field but the name (a renamed case is the same computation)."""
        d = self.to_dict()
        d.pop("name")
        return hashlib.sha1(json.dumps(d, sort_keys=True).encode()).hexdigest()
