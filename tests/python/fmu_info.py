"""What the tests need to know about one packaged FMU, read from its modelDescription.xml."""
from __future__ import annotations

import os
import pathlib
import platform
import zipfile
from dataclasses import dataclass, field

from fmpy import read_model_description

REPO = pathlib.Path(__file__).resolve().parents[2]


def dist_dir() -> pathlib.Path:
    """Folder holding the packaged FMUs (HYDROARM_DIST overrides <repo>/dist)."""
    return pathlib.Path(os.environ.get("HYDROARM_DIST", REPO / "dist")).resolve()


def packaged_fmus() -> list[pathlib.Path]:
    """Every FMU this project exports (dist/hydroarm_*.fmu): new ones are picked up without
    touching the tests. dist/hydraulic_circuit.fmu is built by pythonfmu, not by us, and has its
    own tests (test_hydraulic_system.py)."""
    return sorted(dist_dir().glob("hydroarm_*.fmu"))


@dataclass
class FmuInfo:
    path: pathlib.Path
    unzip_dir: pathlib.Path
    md: object
    model_identifier: str
    guid: str
    so: pathlib.Path
    start: float
    stop: float
    step: float
    cfg: dict = field(default_factory=dict)

    def driver_args(self) -> list[str]:
        """key=value arguments for tests/fmi_driver."""
        return [f"{k}={v}" for k, v in self.cfg.items()]


def _vrs(variables) -> str:
    return ",".join(str(v.valueReference) for v in variables)


def load(path: pathlib.Path, unzip_root: pathlib.Path) -> FmuInfo:
    md = read_model_description(str(path), validate=False)
    assert md.coSimulation is not None, f"{path.name}: no <CoSimulation> element"
    mid = md.coSimulation.modelIdentifier
    unzip_dir = unzip_root / path.stem
    if not unzip_dir.exists():
        with zipfile.ZipFile(path) as z:
            z.extractall(unzip_dir)
    plat = {"Linux": "linux64", "Darwin": "darwin64", "Windows": "win64"}[platform.system()]
    ext = {"linux64": ".so", "darwin64": ".dylib", "win64": ".dll"}[plat]
    so = unzip_dir / "binaries" / plat / (mid + ext)
    de = md.defaultExperiment
    start = float(de.startTime) if de is not None and de.startTime is not None else 0.0
    stop = float(de.stopTime) if de is not None and de.stopTime is not None else start + 1.0
    step = float(de.stepSize) if de is not None and de.stepSize is not None else 1e-3

    v = md.modelVariables
    real = [x for x in v if x.type == "Real"]
    ints = [x for x in v if x.type in ("Integer", "Enumeration")]
    bools = [x for x in v if x.type == "Boolean"]
    strs = [x for x in v if x.type == "String"]
    vr_of = lambda xs: {x.valueReference for x in xs}  # noqa: E731
    all_vrs = {x.valueReference for x in v}
    # FMI 2.0 value references are unique per base type only: a "wrong type" case needs one
    # that no variable of the other types uses.
    not_real = vr_of(ints) | vr_of(bools) | vr_of(strs)

    def gettable_first(xs):
        return sorted(xs, key=lambda x: (x.causality != "output", x.valueReference))

    def settable_after_init(xs):
        return [x for x in xs if x.causality == "input" or (x.causality == "parameter" and x.variability == "tunable")]

    cfg = {
        "so": str(so),
        "guid": md.guid,
        "res": (unzip_dir / "resources").as_uri(),
        "me": int(md.modelExchange is not None),
        "nx": len(md.derivatives),
        "ni": int(md.numberOfEventIndicators or 0),
        "can_state": int(bool(md.coSimulation.canGetAndSetFMUstate)),
        "can_serialize": int(bool(md.coSimulation.canSerializeFMUstate)),
        "dd": int(bool(md.coSimulation.providesDirectionalDerivative)),
        "interp": int(bool(md.coSimulation.canInterpolateInputs)),
        "out_order": int(md.coSimulation.maxOutputDerivativeOrder or 0),
        "h": repr(step),
        "start": repr(start),
        "unknown": max(all_vrs, default=0) + 1000,
        "real_out": _vrs([x for x in real if x.causality == "output"]),
        "real_in": _vrs([x for x in real if x.causality == "input"]),
        "real_fixed": _vrs([x for x in real if x.causality == "parameter" and x.variability == "fixed"]),
        "real_tunable": _vrs([x for x in real if x.causality == "parameter" and x.variability == "tunable"]),
        "real_only": _vrs(gettable_first([x for x in real if x.valueReference not in not_real
                                          and x.causality != "independent"])),
        "int_only": _vrs(gettable_first([x for x in ints if x.valueReference not in vr_of(real)])),
        "bool_only": _vrs(gettable_first([x for x in bools if x.valueReference not in vr_of(real)])),
        "str_only": _vrs(gettable_first([x for x in strs if x.valueReference not in vr_of(real)])),
        "int_in": _vrs(settable_after_init(ints)),
        "bool_in": _vrs(settable_after_init(bools)),
        "str_in": _vrs(settable_after_init(strs)),
        "categories": ",".join(c.name for c in md.logCategories),
    }
    return FmuInfo(path=path, unzip_dir=unzip_dir, md=md, model_identifier=mid, guid=md.guid, so=so,
                   start=start, stop=stop, step=step, cfg=cfg)
