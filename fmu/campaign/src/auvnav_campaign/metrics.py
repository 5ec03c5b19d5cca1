"""Per-run metrics computed from the FMU's truth, estimate and standard-deviation outputs.

Every function here is pure numpy over the arrays one mission produced, so a row depends only on
the mission's outputs (bit-for-bit reproducible on any worker).
"""
import math

import numpy as np

# name -> one-line meaning (README.md repeats these)
METRICS = {
    "rmse_h": "horizontal position RMSE over the whole run, m",
    "rmse_h_conv": "horizontal position RMSE after the convergence time, m",
    "rmse_3d": "3-D position RMSE over the whole run, m",
    "rmse_3d_conv": "3-D position RMSE after the convergence time, m",
    "max_err_h": "largest horizontal position error over the whole run, m",
    "max_err_h_conv": "largest horizontal position error after the convergence time, m",
    "final_err_h": "horizontal position error at the end of the run, m",
    "sigma_h_conv": "the filter's own horizontal bound sqrt(mean(sx^2 + sy^2)) after convergence, m",
    "nees_pos": "mean position NEES after convergence (3 dof, diagonal of P): 3 if consistent",
    "nis_range": "mean slant-range NIS (1 dof) from the outputs: 1 if consistent",
    "accepted": "measurements the filter fused",
    "rejected": "measurements the filter rejected (gate, non-finite, out of order)",
    "diverged": "divergence verdict: non-finite output, or post-convergence error above the limit",
    "wall_time": "seconds the mission took on its worker (not reproducible, excluded from equality)",
    "err_h_quantiles": "percentiles 0..100 of the post-convergence horizontal error, m (for the CDF)",
}

NOT_REPRODUCIBLE = ("wall_time", "worker")

QUANTILES = np.linspace(0.0, 100.0, 101)


def _rms(x):
    return float(math.sqrt(float(np.mean(x)))) if x.size else float("nan")


def compute(t, s, range_obs, range_sigma, fix_sigma, counts, convergence_time, divergence_error):
    """Metrics of one mission.

    t: communication times (n,); s: dict of arrays (n,) with truth_x.. est_x.. sigma_x..;
    range_obs: list per buoy of (r, t, x, y, z) arrays; range_sigma, fix_sigma: the scenario's
    slant-range and buoy-fix standard deviations (fix_sigma per buoy); counts: (accepted, rejected).
    """
    ex = s["est_x"] - s["truth_x"]
    ey = s["est_y"] - s["truth_y"]
    ez = s["est_z"] - s["truth_z"]
    eh2 = ex * ex + ey * ey
    e32 = eh2 + ez * ez
    conv = t >= convergence_time - 1e-9
    eh = np.sqrt(eh2)
    out = {
        "rmse_h": _rms(eh2),
        "rmse_h_conv": _rms(eh2[conv]),
        "rmse_3d": _rms(e32),
        "rmse_3d_conv": _rms(e32[conv]),
        "max_err_h": float(eh.max()) if eh.size else float("nan"),
        "max_err_h_conv": float(eh[conv].max()) if conv.any() else float("nan"),
        "final_err_h": float(eh[-1]) if eh.size else float("nan"),
    }
    sx2, sy2, sz2 = s["sigma_x"] ** 2, s["sigma_y"] ** 2, s["sigma_z"] ** 2
    out["sigma_h_conv"] = _rms((sx2 + sy2)[conv])
    ok = conv & (sx2 > 0) & (sy2 > 0) & (sz2 > 0)
    nees = ex[ok] ** 2 / sx2[ok] + ey[ok] ** 2 / sy2[ok] + ez[ok] ** 2 / sz2[ok]
    out["nees_pos"] = float(np.mean(nees)) if nees.size else float("nan")
    out["nis_range"] = _range_nis(t, s, range_obs, range_sigma, fix_sigma)
    out["accepted"], out["rejected"] = int(counts[0]), int(counts[1])
    finite = all(np.isfinite(a).all() for a in s.values())
    out["diverged"] = bool(not finite or not (out["max_err_h_conv"] <= divergence_error))
    out["err_h_quantiles"] = (
        np.percentile(eh[conv], QUANTILES).tolist() if conv.any() else [float("nan")] * QUANTILES.size
    )
    return out


def _range_nis(t, s, range_obs, range_sigma, fix_sigma):
    """Mean normalised innovation squared of the slant ranges, rebuilt from the outputs.

    At each communication step in which a new range arrived (its time stamp increased), the
    innovation is r - |p_prior - b|, with p_prior the estimate extrapolated to the range's time
    stamp from the two communication points before it (no range is fused between them) and b
    the buoy position sent with the ping; its variance is h^T diag(sx^2, sy^2, sz^2) h
    + range_sigma^2 + fix_sigma^2 (h the unit line of sight). The FMU exposes only the diagonal of
    P, so the cross terms are left out.
    """
    total, n = 0.0, 0
    px, py, pz = s["est_x"], s["est_y"], s["est_z"]
    vx, vy, vz = s["sigma_x"] ** 2, s["sigma_y"] ** 2, s["sigma_z"] ** 2
    for (r, ts, bx, by, bz), fs in zip(range_obs, fix_sigma):
        new = np.flatnonzero((ts[1:] > ts[:-1]) & (ts[1:] >= 0.0)) + 1
        new = new[new >= 2]
        if new.size == 0:
            continue
        k, j = new - 1, new - 2  # the last two communication points before the range
        a = (ts[new] - t[k]) / (t[k] - t[j])  # extrapolate the prior to the range's time
        qx = px[k] + a * (px[k] - px[j])
        qy = py[k] + a * (py[k] - py[j])
        qz = pz[k] + a * (pz[k] - pz[j])
        dx, dy, dz = qx - bx[new], qy - by[new], qz - bz[new]
        dist = np.sqrt(dx * dx + dy * dy + dz * dz)
        good = dist > 0
        hx, hy, hz = dx[good] / dist[good], dy[good] / dist[good], dz[good] / dist[good]
        var = hx * hx * vx[k][good] + hy * hy * vy[k][good] + hz * hz * vz[k][good]
        var = var + range_sigma**2 + fs**2
        nu = r[new][good] - dist[good]
        keep = var > 0
        total += float(np.sum(nu[keep] ** 2 / var[keep]))
        n += int(keep.sum())
    return total / n if n else float("nan")
