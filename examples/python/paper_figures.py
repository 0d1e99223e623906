# %% [markdown]
# # Fig. 7a of Lee & Guo (2010) from Python
#
# The radial knee load f_r on the calf during the trapezoidal flexion, for the bio-joint knee
# (BJK) and the pin joint (PJ), each with and without the exoskeleton (η = 0.5 kg/m), against
# the flexion angle θ like the paper. Runs as a script (`python examples/python/paper_figures.py`,
# it saves `docs/screenshots/fig7a-python.png`) or cell by cell in a notebook (VS Code, Jupyter
# with jupytext). Needs `pip install ./python matplotlib`.

# %%
from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib.pyplot as plt  # without a display matplotlib draws headless (Agg)
import numpy as np

import kneesim

REPO = Path(__file__).resolve().parents[2]

# %% [markdown]
# One call runs the flexion: every series of `flexion.rrd`, keyed by its entity path, in the
# recordings' units (θ in degrees, forces in N), with the recordings' names and colours.

# %%
params = kneesim.Params()  # the paper's case: η = 0.5 kg/m, dt = 1 ms
res = kneesim.flexion(params)
theta = res["trajectory/theta"]
curves = [f"forces/f_r/{knee}/{case}" for knee in ("bjk", "pj") for case in ("no_exo", "exo")]
print(res)
print({k: res.units[k] for k in ["trajectory/theta", *curves]})

# %% [markdown]
# PJ's f_r is singular at θ = 0 (the pin joint's exoskeleton dyad is stretched straight): the
# samples next to it reach thousands of newtons and the exactly singular sample is NaN. Like the
# recordings' plots, the figure opens on a robust range (the 2nd–98th percentile of all curves,
# widened by 15 %) and says what runs off the top.

# %%
def robust_range(values: np.ndarray) -> tuple[float, float]:
    """2nd–98th percentile of the finite values (always including 0), widened by 15 %."""
    v = values[np.isfinite(values)]
    lo, hi = min(np.quantile(v, 0.02, method="nearest"), 0.0), max(np.quantile(v, 0.98, method="nearest"), 0.0)
    pad = 0.15 * max(hi - lo, 1e-9)
    return lo - pad, hi + pad


def figure(res: kneesim.Results) -> plt.Figure:
    fig, ax = plt.subplots(figsize=(8, 5), dpi=120)
    for key in curves:
        ax.plot(theta, res[key], color=res.colors[key], lw=res.widths[key], label=res.labels[key])
    lo, hi = robust_range(np.concatenate([res[k] for k in curves]))
    ax.set_ylim(lo, hi)
    notes = []
    for key in curves:
        v = res[key]
        for side, out in (("above", np.isfinite(v) & (v > hi)), ("below", np.isfinite(v) & (v < lo))):
            if not out.any():
                continue
            i = np.flatnonzero(out)[np.argmax(np.abs(v[out]))]
            notes.append(f"{res.labels[key]}: {v[i]:+.0f} N at θ = {theta[i]:+.3f}°")
            edge, inner = (hi, hi - 0.1 * (hi - lo)) if side == "above" else (lo, lo + 0.1 * (hi - lo))
            ax.annotate("", xy=(theta[i], edge), xytext=(theta[i] + 4.0, inner),
                        arrowprops=dict(arrowstyle="->", color=res.colors[key]))
    singular = [res.labels[k] for k in curves if np.isnan(res[k]).any()]
    if notes:
        text = "off the scale, next to the singularity at θ = 0:\n" + "\n".join(notes)
        if singular:
            text += f"\n(the singular sample itself is NaN: {', '.join(singular)})"
        ax.text(0.98, 0.70, text, transform=ax.transAxes, ha="right", va="top", fontsize=8,
                bbox=dict(boxstyle="round", fc="white", ec="0.8"))
    ax.axhline(0.0, color="0.6", lw=0.6)
    ax.set_xlim(theta[0], theta[-1])
    ax.set_xlabel("θ [deg]")
    ax.set_ylabel(f"f_r [{res.units[curves[0]]}]")
    eta = params.get("exo.eta_kg_per_m")
    ax.set_title(f"Fig. 7a: radial knee load f_r, η = {eta:g} kg/m (kneesim.flexion)")
    ax.grid(alpha=0.3)
    ax.legend(loc="upper right")
    fig.tight_layout()
    return fig


fig = figure(res)

# %%
def main() -> None:
    ap = argparse.ArgumentParser(description="Redraws Fig. 7a with matplotlib from kneesim.flexion.")
    ap.add_argument("--out", type=Path, default=REPO / "docs" / "screenshots" / "fig7a-python.png",
                    help="PNG to write (default docs/screenshots/fig7a-python.png)")
    ap.add_argument("--show", action="store_true", help="also open a window")
    args = ap.parse_args()
    args.out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.out)
    print(f"wrote {args.out}")
    if args.show:
        plt.show()


if __name__ == "__main__":
    main()
