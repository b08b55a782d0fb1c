"""The uncertain parameters of the sweep, their ranges, and the seeded sampling.

Each sample is one point of a scrambled Sobol sequence (scipy.stats.qmc) in the unit cube,
mapped to physical values. Sobol points are a prefix sequence: a sweep of 512 samples
starts with the 256 of the same seed, so a sweep can be extended and resumed.

Every method runs every sample with the same values and the same noise seed (common random
numbers), so methods are compared on identical conditions, sample by sample.
"""
from __future__ import annotations

import dataclasses
import warnings
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

import numpy as np
from scipy.stats import qmc

N_JOINTS = 7
METHODS = ("afsmc", "afsmc_nofuzzy", "smc_exp", "tsmc_leso")
# The paper's ranking by CE (Table: 5.3573 < 5.6341 < 6.0872 < 6.2037), best first.
PAPER_RANKING = ("afsmc", "tsmc_leso", "afsmc_nofuzzy", "smc_exp")
# Communication steps (s) a sample picks from, uniformly.
STEPS = (1e-3, 2e-3, 5e-3)


@dataclasses.dataclass(frozen=True)
class Range:
    """A parameter drawn uniformly in [low, high] (the unit coordinate mapped linearly)."""
    name: str
    low: float
    high: float
    unit: str
    doc: str

    def value(self, u: float) -> float:
        return self.low + (self.high - self.low) * u


# Scalar parameters, then per joint the disturbance amplitude and frequency, then the step.
SCALARS = (
    Range("mass_scale", 0.9, 1.2, "1", "factor on every link mass and inertia (paper: 1.1)"),
    Range("payload_mass", 0.0, 5.0, "kg", "point mass at the origin of frame {7}"),
    Range("friction_scale", 0.5, 2.0, "1", "factor on the friction amplitudes a1, a2, a3 of Eq. 47"),
    Range("noise_q_std", 0.0, 1e-4, "rad", "std of the Gaussian noise on the measured q"),
    Range("noise_dq_std", 0.0, 1e-3, "rad/s", "std of the Gaussian noise on the measured dq"),
)
AMPLITUDE = Range("dist_amp", 0.0, 0.1, "tau_max", "tau_ext amplitude per joint, fraction of tau_max (paper: 0.05)")
FREQUENCY = Range("dist_freq", 0.1, 2.0, "Hz", "tau_ext frequency per joint (paper: 0.5 Hz)")
DIM = len(SCALARS) + 2 * N_JOINTS + 1


def parameter_names() -> list[str]:
    """Columns of a sample, in the order of the unit cube's coordinates."""
    return ([r.name for r in SCALARS] + [f"dist_amp_{j + 1}" for j in range(N_JOINTS)]
            + [f"dist_freq_{j + 1}" for j in range(N_JOINTS)] + ["h"])


def unit_samples(n: int, seed: int) -> np.ndarray:
    """The first n points of the scrambled Sobol sequence of `seed`, shape (n, DIM)."""
    with warnings.catch_warnings():
        # Sobol's balance is best at powers of two; any n is a valid prefix.
        warnings.simplefilter("ignore", UserWarning)
        return qmc.Sobol(d=DIM, scramble=True, seed=seed).random(n)


def noise_seed(seed: int, sample: int) -> int:
    """The sensor-noise seed of a sample: a function of (sweep seed, sample index) alone, below
    2^63 (so it stays an int64 column)."""
    return int(np.random.SeedSequence([seed, sample]).generate_state(1, np.uint64)[0]) >> 1


def samples(n: int, seed: int) -> list[dict]:
    """The n samples of the sweep `seed` as dicts of physical values (plus `sample`, `noise_seed`)."""
    out = []
    for i, u in enumerate(unit_samples(n, seed)):
        s: dict = {"sample": i}
        for k, r in enumerate(SCALARS):
            s[r.name] = r.value(float(u[k]))
        base = len(SCALARS)
        for j in range(N_JOINTS):
            s[f"dist_amp_{j + 1}"] = AMPLITUDE.value(float(u[base + j]))
            s[f"dist_freq_{j + 1}"] = FREQUENCY.value(float(u[base + N_JOINTS + j]))
        s["h"] = STEPS[min(int(u[-1] * len(STEPS)), len(STEPS) - 1)]
        s["noise_seed"] = noise_seed(seed, i)
        out.append(s)
    return out


def _starts(fmu: Path, prefixes: tuple[str, ...]) -> dict[str, float]:
    """Start values of the Real variables of `fmu` whose names start with one of `prefixes`."""
    with zipfile.ZipFile(fmu) as z:
        root = ET.fromstring(z.read("modelDescription.xml"))
    out = {}
    for v in root.iter("ScalarVariable"):
        name = v.get("name", "")
        real = v.find("Real")
        if name.startswith(prefixes) and real is not None and real.get("start") is not None:
            out[name] = float(real.get("start"))
    return out


@dataclasses.dataclass(frozen=True)
class Nominal:
    """What the mapping of a sample onto FMU variables needs from the packaged FMUs."""
    tau_max: tuple[float, ...]         # controller tau_max[i] (N m)
    friction: dict[str, float]         # plant friction.a1[i], a2[i], a3[i] start values

    @staticmethod
    def from_dist(dist: Path) -> "Nominal":
        ctrl = _starts(dist / "hydroarm_controller.fmu", ("tau_max[",))
        fric = _starts(dist / "hydroarm_plant.fmu", ("friction.a1[", "friction.a2[", "friction.a3["))
        tau_max = tuple(ctrl[f"tau_max[{j + 1}]"] for j in range(N_JOINTS))
        if len(fric) != 3 * N_JOINTS:
            raise ValueError(f"{dist}: expected 21 friction amplitudes in the plant, found {sorted(fric)}")
        return Nominal(tau_max, fric)


def run_spec(sample: dict, method: str, nominal: Nominal, stop_time: float | None = None) -> dict:
    """The `hydroarm batch` input line of (sample, method)."""
    fs = sample["friction_scale"]
    set_ = {"plant.mass_scale": sample["mass_scale"], "plant.payload_mass": sample["payload_mass"]}
    set_.update({f"plant.{k}": v * fs for k, v in nominal.friction.items()})
    spec = {
        "id": [sample["sample"], method],
        "method": method,
        "h": sample["h"],
        "set": set_,
        "tau_ext": {
            "amplitude": [sample[f"dist_amp_{j + 1}"] * nominal.tau_max[j] for j in range(N_JOINTS)],
            "frequency_hz": [sample[f"dist_freq_{j + 1}"] for j in range(N_JOINTS)],
        },
        "noise": {"q_std": sample["noise_q_std"], "dq_std": sample["noise_dq_std"], "seed": sample["noise_seed"]},
    }
    if stop_time is not None:
        spec["stop_time"] = stop_time
    return spec
