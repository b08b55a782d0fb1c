"""Issue 6: the plant and controller FMUs coupled with fmpy (``cosim.py``), checked against the
paper's tracking bars, the in-process Rust closed loop, an independent evaluation of the planned
trajectory and the Rust master ``hydroarm simulate``.

    tests/.venv/bin/pytest tests/python/test_cosim.py -x -q

Needs dist/hydroarm_plant.fmu and dist/hydroarm_controller.fmu (``hydroarm package``; or
HYDROARM_DIST), cargo (for the in-process reference ``closed_loop_json`` example) and
target/release/hydroarm (for the ``simulate`` comparison). Writes the CE-vs-step table and the
per-run figures to out/cosim/ (HYDROARM_COSIM_OUT overrides) and prints them.
"""
from __future__ import annotations

import csv
import json
import os
import pathlib
import subprocess
import sys

import numpy as np
import pytest

sys.path.insert(0, str(pathlib.Path(__file__).parent))
import cosim  # noqa: E402
import fmu_info  # noqa: E402

REPO = fmu_info.REPO
N = cosim.N
RMS_BAR = 2e-3  # rad, per joint after 0.2 s (controller issue)
MAX_BAR = 1e-2  # rad
CE_EC_REL = 1e-9  # fmpy vs in-process Rust closed loop
CSV_TOL = 1e-12  # fmpy vs hydroarm simulate, relative to max(1, |value|)
STEPS = (0.5e-3, 1e-3, 2e-3, 5e-3)


out_dir = cosim.out_dir


@pytest.fixture(scope="module", autouse=True)
def _fmus_present():
    for stem in ("hydroarm_plant", "hydroarm_controller"):
        p = fmu_info.dist_dir() / f"{stem}.fmu"
        if not p.exists():
            pytest.fail(f"{p} missing: run `cargo run --release --bin hydroarm -- package --out dist`")


# One fmpy run per (method, scenario, step), shared by the tests of this module.
_runs: dict = {}


@pytest.fixture(scope="module", autouse=True)
def _summary(request):
    """After the module: out/cosim/runs.{json,md} with CE/EC, errors and wall time of every
    coupled run of the session, also printed to the terminal (numbers for the README)."""
    yield
    if not _runs:
        return
    rows = []
    for (method, scenario, step), r in sorted(_runs.items()):
        m = r.metrics
        rows.append({"method": method, "scenario": scenario, "step": step, "ce": m.ce, "ec": m.ec,
                     "rms": m.rms.tolist(), "max": m.max.tolist(), "peak_tau": m.peak_tau.tolist(),
                     "steps": r.steps, "wall_s": r.wall_s})
    md = ["| method | scenario | step (ms) | CE (rad) | EC (N m) | max abs e j6 (rad) | max abs e other (rad) | wall (s) |",
          "|---|---|---|---|---|---|---|---|"]
    for x in rows:
        other = max(x["max"][i] for i in range(N) if i != 5)
        md.append(f"| {x['method']} | {x['scenario']} | {x['step'] * 1e3:g} | {x['ce']:.6f} | {x['ec']:.6e} | "
                  f"{x['max'][5]:.3e} | {other:.3e} | {x['wall_s']:.2f} |")
    d = out_dir()
    (d / "runs.json").write_text(json.dumps(rows, indent=1))
    (d / "runs.md").write_text("\n".join(md) + "\n")
    capman = request.config.pluginmanager.getplugin("capturemanager")
    with capman.global_and_fixture_disabled():
        print(f"\nfmpy-coupled runs of this session (also {d / 'runs.md'}):\n" + "\n".join(md))


def coupled(method="afsmc", scenario="nominal", step=1e-3) -> cosim.Run:
    key = (method, scenario, step)
    if key not in _runs:
        _runs[key] = cosim.run(method, scenario, step)
    return _runs[key]


_rust: dict = {}


def rust_closed_loop(method="afsmc", scenario="nominal", step=1e-3) -> dict:
    """Metrics of the in-process Rust closed loop (control/examples/closed_loop_json.rs)."""
    key = (method, scenario, step)
    if key not in _rust:
        cmd = ["cargo", "run", "--release", "-q", "-p", "hydroarm-control", "--example", "closed_loop_json",
               "--", "--method", method, "--scenario", scenario, "--step", repr(step)]
        p = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True, timeout=1800)
        assert p.returncode == 0, f"{' '.join(cmd)} failed:\n{p.stderr[-3000:]}"
        _rust[key] = json.loads(p.stdout.strip().splitlines()[-1])
    return _rust[key]


def rel(a: float, b: float) -> float:
    return abs(a - b) / max(abs(b), 1e-300)


# ------------------------------------------------------------------------------------ tracking
def test_afsmc_paper_scenario_meets_tracking_bars():
    r = coupled("afsmc", "nominal")
    m = r.metrics
    assert r.steps == round(13.87 / 1e-3) and m.samples == 1388
    for i in range(N):
        assert m.rms[i] < RMS_BAR, f"joint {i + 1}: RMS |e| {m.rms[i]:.3e} rad >= {RMS_BAR}"
        assert m.max[i] < MAX_BAR, f"joint {i + 1}: max |e| {m.max[i]:.3e} rad >= {MAX_BAR}"
    # The same bars against the harness's own reference (not the controller's q_d output).
    q_ref, _, _ = cosim.reference(r.t)
    late = r.t >= cosim.STATS_FROM - 1e-12
    err = r.q[late] - q_ref[late]
    assert np.all(np.sqrt(np.mean(err**2, axis=0)) < RMS_BAR)
    assert np.all(np.max(np.abs(err), axis=0) < MAX_BAR)


@pytest.mark.parametrize("scenario", ["nominal", "robustness"])
@pytest.mark.parametrize("method", cosim.METHODS)
def test_every_method_runs_and_matches_the_in_process_loop(method, scenario):
    r = coupled(method, scenario)
    m = r.metrics
    assert r.steps == 13870 and r.t[-1] == pytest.approx(13.87, abs=1e-12)
    for name, a in r.series.items():
        assert np.all(np.isfinite(a)), f"{name} not finite"
    assert np.all(np.abs(r.tau) <= cosim.TAU_MAX * (1 + 1e-12)), "torque above tau_max"
    # The controller reports e = q - q_d of the measured q it was given at that instant.
    np.testing.assert_allclose(r.e, r.q - r.q_d, rtol=0, atol=1e-14)
    if scenario == "robustness":
        expected = cosim.TAU_MAX * 0.05 * np.sin(np.pi * r.t)[:, None]
        np.testing.assert_allclose(r.tau_ext, expected, rtol=0, atol=1e-9)
    # Every method tracks (sanity bound, far above the afsmc bars: the point is "no divergence").
    assert np.all(m.max < 0.1), f"max |e| {m.max}"
    ref = rust_closed_loop(method, scenario)
    assert ref["samples"] == m.samples and ref["n"] == r.steps + 1
    assert rel(m.ce, ref["ce"]) < CE_EC_REL, f"CE fmpy {m.ce!r} vs Rust {ref['ce']!r}"
    assert rel(m.ec, ref["ec"]) < CE_EC_REL, f"EC fmpy {m.ec!r} vs Rust {ref['ec']!r}"
    for i in range(N):
        assert rel(m.rms[i], ref["rms"][i]) < CE_EC_REL and rel(m.max[i], ref["max"][i]) < CE_EC_REL


def test_controller_issue_bars_through_the_fmus():
    """Issue 5's remaining bars, now through the two FMUs: nominal CE below the paper's and EC
    within 5 % of it; robustness max |e| after 0.2 s under 5e-3 rad on joints 1-5, 7 (joint 6 is
    torque-limited); observer check RMS(F_obs - (tau_f - tau_ext)) after 1 s under 20 % of
    |tau_ext| on joints 1-5, 7."""
    nom = coupled("afsmc", "nominal").metrics
    assert nom.ce < 5.3573 and abs(nom.ec / 2.2522e6 - 1) < 0.05
    rob = coupled("afsmc", "robustness").metrics
    for i in (0, 1, 2, 3, 4, 6):
        assert rob.max[i] < 5e-3, f"robustness, joint {i + 1}: max |e| {rob.max[i]:.3e}"
    r = coupled("afsmc", "observer_check")
    late = r.t >= 1.0 - 1e-12
    f_true = r.tau_f - r.tau_ext
    rms = np.sqrt(np.mean((r.F_obs[late] - f_true[late]) ** 2, axis=0))
    ratio = rms / np.abs(r.tau_ext[0])
    for i in (0, 1, 2, 3, 4, 6):
        assert ratio[i] < 0.2, f"observer check, joint {i + 1}: RMS error {100 * ratio[i]:.1f} % of tau_ext"


@pytest.mark.parametrize("scenario", ["nominal", "robustness"])
def test_afsmc_lowers_ce_against_traditional_smc(scenario):
    a, s = coupled("afsmc", scenario).metrics, coupled("smc_exp", scenario).metrics
    assert a.ce < s.ce, f"afsmc CE {a.ce} >= smc_exp CE {s.ce}"


# ----------------------------------------------------------------------------------- reference
def test_reference_equals_the_independent_trajectory():
    ctrl = cosim.Slave(cosim.fmu_path("hydroarm_controller"), "defaults")
    try:
        starts = {n: float(v.start) for n, v in ctrl.vars.items() if v.start is not None}
    finally:
        ctrl.fmu.freeInstance()
    # The harness's tables are the FMU's defaults (else the comparison below would be vacuous).
    for j in range(8):
        for i in range(N):
            assert starts[f"wp[{j + 1}].q[{i + 1}]"] == cosim.WAYPOINTS[j, i]
    assert [starts[f"t_seg[{s + 1}]"] for s in range(7)] == list(cosim.T_SEG)

    r = coupled("afsmc", "nominal")
    q, dq, ddq = cosim.reference(r.t)
    np.testing.assert_allclose(r.q_d, q, rtol=0, atol=1e-12)
    np.testing.assert_allclose(r.dq_d, dq, rtol=0, atol=1e-11)
    np.testing.assert_allclose(r.ddq_d, ddq, rtol=0, atol=1e-10)
    # The reference passes through every waypoint at the segment boundaries, at rest.
    t_wp = np.cumsum((0.0,) + cosim.T_SEG)
    k = np.rint(t_wp / r.step).astype(int)
    np.testing.assert_allclose(r.q_d[k], cosim.WAYPOINTS, rtol=0, atol=1e-12)
    np.testing.assert_allclose(r.dq_d[k], 0.0, rtol=0, atol=1e-12)


# --------------------------------------------------------------------- fmpy vs hydroarm simulate
def hydroarm_bin() -> pathlib.Path:
    """The release `hydroarm` that tests/run.sh built (in $CARGO_TARGET_DIR if set)."""
    target = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))
    return target / "release" / "hydroarm"


@pytest.mark.parametrize("method,scenario", [("afsmc", "nominal"), ("tsmc_leso", "robustness")])
def test_fmpy_and_hydroarm_simulate_give_the_same_columns(method, scenario, tmp_path):
    exe = hydroarm_bin()
    if not exe.exists():
        pytest.fail(f"{exe} missing (cargo build --release --bin hydroarm)")
    help_ = subprocess.run([str(exe), "simulate", "--help"], capture_output=True, text=True)
    if help_.returncode != 0 or "--out" not in help_.stdout:
        pytest.fail(f"`hydroarm simulate` not available yet:\n{help_.stdout}{help_.stderr}")
    cmd = [str(exe), "simulate", "--method", method, "--scenario", scenario, "--step", "0.001",
           "--dist", str(fmu_info.dist_dir()), "--out", str(tmp_path)]
    p = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, f"{' '.join(cmd)}:\n{p.stdout[-2000:]}{p.stderr[-2000:]}"
    files = sorted(tmp_path.glob("*.csv"))
    assert len(files) == 1, f"expected one CSV in {tmp_path}, got {[f.name for f in files]}"
    with open(files[0], newline="") as f:
        rows = list(csv.reader(f))
    header, data = rows[0], np.array(rows[1:], dtype=float)
    mine = coupled(method, scenario).columns()
    missing = [h for h in header if h not in mine]
    assert not missing, f"columns of hydroarm simulate the harness does not have: {missing}"
    for core in ("t", "q[1]", "q_d[7]", "e[6]", "tau[6]", "s[1]", "F_obs[2]", "F_fuzzy[3]"):
        assert core in header, f"hydroarm simulate CSV lacks {core}"
    assert data.shape[0] == len(mine["t"]), f"rows {data.shape[0]} vs {len(mine['t'])}"
    worst = (0.0, "")
    for j, name in enumerate(header):
        a, b = data[:, j], mine[name]
        d = np.max(np.abs(a - b) / np.maximum(1.0, np.abs(b)))
        worst = max(worst, (float(d), name))
    assert worst[0] <= CSV_TOL, f"largest difference {worst[0]:.3e} in column {worst[1]}"


# ------------------------------------------------------------------------------------ sampling
def test_communication_step(capsys):
    table = []
    for h in STEPS:
        r = coupled("afsmc", "nominal", h)  # a 5 ms step must run without error, too
        m = r.metrics
        assert m.samples == 1388, f"h = {h}: {m.samples} samples"
        assert np.all(np.isfinite(r.tau)) and np.all(np.isfinite(r.q))
        table.append({"step_ms": h * 1e3, "steps": r.steps, "ce": m.ce, "ec": m.ec,
                      "max_e": m.max.tolist(), "rms_e": m.rms.tolist(), "wall_s": r.wall_s})
    ce = {row["step_ms"]: row["ce"] for row in table}
    md = ["| step (ms) | steps | CE (rad) | EC (N m) | max abs e, joint 6 (rad) | max abs e, other joints (rad) | wall (s) |",
          "|---|---|---|---|---|---|---|"]
    for row in table:
        other = max(row["max_e"][i] for i in range(N) if i != 5)
        md.append(f"| {row['step_ms']:g} | {row['steps']} | {row['ce']:.6f} | {row['ec']:.6e} | "
                  f"{row['max_e'][5]:.3e} | {other:.3e} | {row['wall_s']:.2f} |")
    d = out_dir()
    (d / "ce_vs_step.json").write_text(json.dumps(table, indent=1))
    (d / "ce_vs_step.md").write_text("\n".join(md) + "\n")
    with capsys.disabled():
        print("\nafsmc, nominal, CE against the communication step (fmpy):\n" + "\n".join(md))
    assert ce[0.5] <= 1.05 * ce[1.0], f"CE at 0.5 ms {ce[0.5]} > 1.05 x CE at 1 ms {ce[1.0]}"
