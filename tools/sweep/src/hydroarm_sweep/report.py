"""The report of a sweep: CE distributions per method, pairwise win probabilities on the same
sample, rank correlations of CE with each uncertain parameter, and whether the paper's
ranking holds, as PNG files and a markdown summary (report.md) in the output folder."""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
from scipy.stats import spearmanr  # noqa: E402

from . import space  # noqa: E402

# The parameters the sensitivity is computed for (per-joint amplitudes and frequencies each).
PARAMETERS = space.parameter_names()


def ce_table(df: pd.DataFrame, methods: list[str]) -> pd.DataFrame:
    """CE per sample (rows) and method (columns), samples where every method ran ok."""
    ok = df[df["status"] == "ok"]
    wide = ok.pivot(index="sample", columns="method", values="ce")
    return wide[[m for m in methods if m in wide.columns]].dropna()


def win_probabilities(wide: pd.DataFrame) -> pd.DataFrame:
    """P(CE of row method < CE of column method) over the samples of `wide`."""
    ms = list(wide.columns)
    p = pd.DataFrame(np.nan, index=ms, columns=ms)
    for a in ms:
        for b in ms:
            if a != b:
                p.loc[a, b] = float((wide[a] < wide[b]).mean())
    return p


def sensitivity(df: pd.DataFrame, methods: list[str]) -> pd.DataFrame:
    """Spearman rank correlation of CE with each parameter, per method (rows: parameters)."""
    ok = df[df["status"] == "ok"]
    out = pd.DataFrame(index=PARAMETERS, columns=methods, dtype=float)
    for m in methods:
        sub = ok[ok["method"] == m]
        for p in PARAMETERS:
            if len(sub) > 2 and sub[p].nunique() > 1:
                out.loc[p, m] = spearmanr(sub[p], sub["ce"]).statistic
    return out


def ranking(wide: pd.DataFrame) -> dict:
    """How often each method is best, mean rank, and how often the paper's order holds."""
    ranks = wide.rank(axis=1, method="min")
    paper = [m for m in space.PAPER_RANKING if m in wide.columns]
    ce = wide[paper].to_numpy()
    ordered = np.all(ce[:, :-1] < ce[:, 1:], axis=1)
    return {
        "best": (ranks == 1).mean().to_dict(),
        "mean_rank": ranks.mean().to_dict(),
        "median_ce": wide.median().to_dict(),
        "paper_order": paper,
        "paper_order_fraction": float(ordered.mean()) if len(wide) else float("nan"),
        "median_order": list(wide.median().sort_values().index),
    }


def _plot_ce(wide: pd.DataFrame, path: Path) -> None:
    fig, ax = plt.subplots(figsize=(7, 4.2))
    ax.boxplot([wide[m] for m in wide.columns], tick_labels=list(wide.columns), showfliers=True)
    ax.set_yscale("log")
    ax.set_ylabel("CE (rad)")
    ax.set_title(f"CE over {len(wide)} sampled uncertainties (same samples for every method)")
    ax.grid(True, axis="y", alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def _plot_matrix(mat: pd.DataFrame, path: Path, title: str, cmap: str, vmin: float, vmax: float) -> None:
    fig, ax = plt.subplots(figsize=(1.6 + 1.1 * mat.shape[1], 1.2 + 0.32 * mat.shape[0]))
    im = ax.imshow(mat.to_numpy(dtype=float), cmap=cmap, vmin=vmin, vmax=vmax, aspect="auto")
    ax.set_xticks(range(mat.shape[1]), mat.columns, rotation=30, ha="right")
    ax.set_yticks(range(mat.shape[0]), mat.index)
    for (i, j), v in np.ndenumerate(mat.to_numpy(dtype=float)):
        if np.isfinite(v):
            ax.text(j, i, f"{v:.2f}", ha="center", va="center", fontsize=7)
    ax.set_title(title, fontsize=9)
    fig.colorbar(im, ax=ax)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def _md(df: pd.DataFrame, fmt: str) -> str:
    cols = list(df.columns)
    lines = ["| | " + " | ".join(cols) + " |", "|---" * (len(cols) + 1) + "|"]
    for idx, row in df.iterrows():
        lines.append(f"| {idx} | " + " | ".join("-" if pd.isna(v) else format(v, fmt) for v in row) + " |")
    return "\n".join(lines)


def write_report(df: pd.DataFrame, out: Path) -> Path:
    """PNG figures and report.md in `out`; returns the markdown's path."""
    out.mkdir(parents=True, exist_ok=True)
    methods = [m for m in space.METHODS if m in set(df["method"])]
    wide = ce_table(df, methods)
    status = df.groupby(["method", "status"]).size().unstack(fill_value=0)
    md = ["# hydroarm-sweep report", "",
          f"{df['sample'].nunique()} samples x {len(methods)} methods = {len(df)} runs; "
          f"{len(wide)} samples with every method ok. Runs by status:", "", _md(status, "d"), ""]
    if len(wide) == 0:
        md.append("No sample where every method ran ok: no comparison.")
    else:
        _plot_ce(wide, out / "ce_by_method.png")
        wins = win_probabilities(wide)
        _plot_matrix(wins, out / "win_probability.png", "P(CE row < CE column), same sample", "RdBu", 0, 1)
        sens = sensitivity(df, methods)
        _plot_matrix(sens, out / "sensitivity.png", "Spearman rank correlation of CE with each parameter",
                     "RdBu_r", -1, 1)
        r = ranking(wide)
        q = wide.quantile([0.05, 0.5, 0.95]).T
        q.columns = ["CE p5 (rad)", "CE median (rad)", "CE p95 (rad)"]
        q["best on (fraction)"] = pd.Series(r["best"])
        q["mean rank"] = pd.Series(r["mean_rank"])
        holds = " < ".join(r["paper_order"])
        paper = r["paper_order"]
        pairs = [f"{a} < {b}: {100 * wins.loc[a, b]:.1f} %" for i, a in enumerate(paper) for b in paper[i + 1:]]
        md += ["## CE per method", "", "![CE](ce_by_method.png)", "", _md(q, ".4g"), "",
               "## Does the paper's ranking hold?", "",
               f"Paper order ({holds}) holds on {100 * r['paper_order_fraction']:.1f} % of the samples; "
               f"order of the median CE: {' < '.join(r['median_order'])}. Each pair of the paper's order, "
               f"fraction of the samples where it holds: {'; '.join(pairs)}.", "",
               "## Pairwise win probability (same sample)", "", "![wins](win_probability.png)", "",
               _md(wins, ".3f"), "",
               "## Sensitivity: Spearman rank correlation of CE with each parameter", "",
               "![sensitivity](sensitivity.png)", "", _md(sens, "+.2f"), ""]
    ok = df[df["status"] == "ok"]
    if len(ok):
        md += [f"Wall time per run: median {1e3 * ok['wall_s'].median():.1f} ms "
               f"(loop {1e3 * ok['loop_wall_s'].median():.1f} ms).", ""]
    failed = df[df["status"] != "ok"]
    if len(failed):
        md += ["## Failed runs", "", "| sample | method | status | error |", "|---|---|---|---|"]
        md += [f"| {r.sample} | {r.method} | {r.status} | {str(r.error)[:200]} |" for r in failed.itertuples()]
    path = out / "report.md"
    path.write_text("\n".join(md) + "\n")
    return path
