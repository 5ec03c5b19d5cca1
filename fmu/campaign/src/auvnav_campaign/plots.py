"""Plots of a campaign's rows: heatmap of post-convergence horizontal RMSE over two grid axes,
CDF of the post-convergence horizontal error, RMSE against the filter's own bound."""
import pathlib

import numpy as np

from .metrics import QUANTILES


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _label(v):
    return f"{v:g}" if isinstance(v, float) else str(v)


def all_plots(out, campaign, rows):
    out = pathlib.Path(out)
    written = []
    have = set(rows[0])
    if "rmse_h_conv" in have:
        written.append(heatmap(out / "heatmap_rmse_h_conv.png", campaign, rows))
    if "err_h_quantiles" in have:
        written.append(error_cdf(out / "cdf_err_h.png", campaign, rows))
    if {"rmse_h_conv", "sigma_h_conv"} <= have:
        written.append(rmse_vs_bound(out / "rmse_vs_bound.png", campaign, rows))
    return written


def heatmap(path, campaign, rows):
    """Median over seeds (and over any other axes) of rmse_h_conv per cell; one axis: a line
    with the 5-95 % band."""
    plt = _plt()
    axes = campaign.heatmap
    fig, ax = plt.subplots(figsize=(5.6, 4.2), dpi=80)
    if len(axes) == 2:
        xs, ys = campaign.axes[axes[0]], campaign.axes[axes[1]]
        grid = np.full((len(ys), len(xs)), np.nan)
        for j, y in enumerate(ys):
            for i, x in enumerate(xs):
                v = [r["rmse_h_conv"] for r in rows if r[axes[0]] == x and r[axes[1]] == y]
                v = np.array(v, dtype=float)
                v = v[np.isfinite(v)]
                if v.size:
                    grid[j, i] = np.median(v)
        im = ax.imshow(np.log10(grid), origin="lower", aspect="auto", cmap="viridis")
        for j in range(len(ys)):
            for i in range(len(xs)):
                if np.isfinite(grid[j, i]):
                    ax.text(i, j, f"{grid[j, i]:.2g}", ha="center", va="center", fontsize=7,
                            color="w" if grid[j, i] < np.nanmedian(grid) else "k")
        ax.set_xticks(range(len(xs)), [_label(x) for x in xs], fontsize=8)
        ax.set_yticks(range(len(ys)), [_label(y) for y in ys], fontsize=8)
        ax.set_xlabel(axes[0])
        ax.set_ylabel(axes[1])
        fig.colorbar(im, ax=ax, label="log10 median RMSE_h after convergence [m]")
    else:
        key = list(campaign.axes)[0]
        xs = campaign.axes[key]
        med, lo, hi = [], [], []
        for x in xs:
            v = np.array([r["rmse_h_conv"] for r in rows if r[key] == x], dtype=float)
            v = v[np.isfinite(v)]
            med.append(np.median(v) if v.size else np.nan)
            lo.append(np.percentile(v, 5) if v.size else np.nan)
            hi.append(np.percentile(v, 95) if v.size else np.nan)
        pos = range(len(xs))
        ax.fill_between(pos, lo, hi, alpha=0.3, label="5-95 %")
        ax.plot(pos, med, "o-", label="median")
        ax.set_xticks(pos, [_label(x) for x in xs])
        ax.set_xlabel(key)
        ax.set_ylabel("RMSE_h after convergence [m]")
        ax.legend()
    ax.set_title(f"{campaign.name}: horizontal RMSE after {campaign.convergence_time:g} s",
                 fontsize=9)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path


def error_cdf(path, campaign, rows):
    """The pooled CDF of the post-convergence horizontal error per value of the first axis
    (every run has the same number of samples, so the pooled CDF is the mean of the per-run
    CDFs, each rebuilt from its stored percentiles)."""
    plt = _plt()
    key = campaign.heatmap[0] if campaign.heatmap else list(campaign.axes)[0]
    fig, ax = plt.subplots(figsize=(5.6, 4.2), dpi=80)
    q = np.array([r["err_h_quantiles"] for r in rows], dtype=float)
    finite = q[np.isfinite(q).all(axis=1)]
    if finite.size == 0:
        plt.close(fig)
        return None
    lo = max(np.percentile(finite[:, 1], 1), 1e-4)
    hi = np.percentile(finite[:, -1], 99.5)
    x = np.geomspace(lo, max(hi, lo * 10), 200)
    for value in campaign.axes[key]:
        qs = np.array([r["err_h_quantiles"] for r in rows if r[key] == value], dtype=float)
        qs = qs[np.isfinite(qs).all(axis=1)]
        if not qs.size:
            continue
        cdf = np.mean([np.interp(x, qi, QUANTILES / 100.0) for qi in qs], axis=0)
        ax.plot(x, cdf, label=f"{_label(value)}")
    ax.set_xscale("log")
    ax.set_xlabel("horizontal error after convergence [m]")
    ax.set_ylabel("fraction of time x runs")
    ax.legend(title=key, fontsize=7, title_fontsize=7)
    ax.grid(alpha=0.3)
    ax.set_title(f"{campaign.name}: CDF of horizontal error", fontsize=9)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path


def rmse_vs_bound(path, campaign, rows):
    """Each run's post-convergence RMSE against the filter's own sigma bound: on the diagonal
    when the filter's covariance is honest, above it when the filter is over-confident."""
    plt = _plt()
    key = campaign.heatmap[-1] if campaign.heatmap else list(campaign.axes)[0]
    fig, ax = plt.subplots(figsize=(5.6, 4.2), dpi=80)
    values = campaign.axes[key]
    cmap = plt.get_cmap("viridis", max(len(values), 2))
    allv = []
    for i, value in enumerate(values):
        b = np.array([r["sigma_h_conv"] for r in rows if r[key] == value], dtype=float)
        e = np.array([r["rmse_h_conv"] for r in rows if r[key] == value], dtype=float)
        ok = np.isfinite(b) & np.isfinite(e) & (b > 0) & (e > 0)
        ax.scatter(b[ok], e[ok], s=6, color=cmap(i), label=_label(value))
        allv += list(b[ok]) + list(e[ok])
    if allv:
        lo, hi = min(allv), max(allv)
        ax.plot([lo, hi], [lo, hi], "k--", lw=0.8, label="RMSE = bound")
    ax.set_xscale("log")
    ax.set_yscale("log")
    from matplotlib.ticker import NullFormatter

    ax.xaxis.set_minor_formatter(NullFormatter())  # minor labels overlap on a short decade
    ax.set_xlabel("filter bound sqrt(mean(sx^2 + sy^2)) after convergence [m]")
    ax.set_ylabel("RMSE_h after convergence [m]")
    ax.legend(title=key, fontsize=7, title_fontsize=7, markerscale=2)
    ax.set_title(f"{campaign.name}: RMSE against the filter's bound", fontsize=9)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path
