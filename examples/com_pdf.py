"""The centre-of-mass PDF of a run from Python (the study's Fig. 4 for one N), with numpy and
matplotlib: P(r_m) from the time series against the Gaussian of the same σ, beside the one
granclust computed.

    pip install .                                   # the granclust module (and numpy)
    granclust run --out granclust-out               # or granclust.run(Scene.default(), "granclust-out")
    python examples/com_pdf.py granclust-out --out com_pdf_py.png

A 2D Gaussian wandering of r_m has P(r_m) = exp(−r_m²/σ²)/(πσ²) with σ² = ⟨r_m²⟩ and
2π ∫ P r dr = 1 (docs/physics.md §2, after Meerson et al., Granular Matter 2008); granclust
bins it the same way.
`--no-plot` prints the numbers only (the test suite runs it so, without matplotlib).
"""

import argparse

import numpy as np

import granclust


def com_pdf(rd: granclust.RunDir, bins: int = 30):
    """(bin centres r/R, counts, P in 1/R², Gaussian P, σ/R) from the time series after the
    transient, binned as granclust bins it: 30 equal bins from 0 to the largest r_m."""
    an = rd.analysis()
    start = an["steady_state"]["analysed_from"]
    radius = rd.summary["scene"]["container"]["radius"]
    s = rd.series
    keep = s["time"] >= start
    x, y = s["com_x"][keep], s["com_y"][keep]
    r = np.sqrt((x * x + y * y) / (radius * radius))
    sigma = np.sqrt(np.mean(r**2))
    dr = r.max() * (1 + 1e-9) / bins
    counts = np.bincount(np.minimum((r / dr).astype(int), bins - 1), minlength=bins)
    lo, hi = np.arange(bins) * dr, np.arange(1, bins + 1) * dr
    # Normalised so that 2π Σ P r Δr = 1: each annulus's share over its area.
    pdf = counts / (len(r) * np.pi * (hi**2 - lo**2))
    mid = 0.5 * (lo + hi)
    gauss = np.exp(-(mid**2) / sigma**2) / (np.pi * sigma**2)
    return mid, counts, pdf, gauss, sigma


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run", help="a finished run directory")
    ap.add_argument("--out", default="com_pdf_py.png", help="the figure (PNG or SVG)")
    ap.add_argument("--no-plot", action="store_true", help="print the numbers, draw nothing")
    a = ap.parse_args()
    rd = granclust.RunDir(a.run)
    mid, counts, pdf, gauss, sigma = com_pdf(rd)
    mine = rd.analysis()["com"]["sigma_over_R"]
    # granclust's σ is the block estimate (whole blocks of the series), so it can differ from
    # the plain mean over every row in the last digits.
    print(f"sigma/R: numpy mean over {counts.sum()} rows = {sigma:.6f}, granclust block estimate = {mine:.6f}")
    if a.no_plot:
        return
    try:
        import matplotlib
    except ModuleNotFoundError:
        raise SystemExit(
            "com_pdf.py: drawing needs matplotlib (pip install matplotlib, or pip install '.[examples]'); "
            "--no-plot prints the numbers without it"
        ) from None

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ours = rd.com_pdf()
    fig, ax = plt.subplots(figsize=(6, 4.2))
    ax.semilogy(mid**2, pdf, "o", ms=4, label="numpy, from timeseries.csv")
    ax.semilogy(ours["r_mid_over_R_squared"], ours["pdf"], "x", ms=5, label="granclust (com_pdf.csv)")
    ax.semilogy(mid**2, gauss, "-", label=f"Gaussian, σ/R = {sigma:.4f}")
    ax.set_xlabel("(r_m / R)²")
    ax.set_ylabel("P(r_m)  [1/R²]")
    ax.set_title(f"N = {rd.summary['scene']['particles']['n']}")
    ax.legend()
    fig.tight_layout()
    fig.savefig(a.out, dpi=120)
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
