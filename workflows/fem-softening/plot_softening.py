"""Figures and band widths of the softening biaxial study (see docs/fem.md).

For each run folder (fem-run output) it plots q/sigma2 against eps11 (compression positive),
maps of sqrt(J2) of the strain deviator at eps11 = 3 % and at the end, and measures the band
width at the end: the band direction is the principal axis of the Gauss points whose
equivalent plastic strain k exceeds 10 % of its maximum; across the central half of the band
(away from the boundaries) the k-weighted standard deviation s of the distance to the band
axis gives the width sqrt(12) s (exact for a uniform profile).
"""
import argparse
import csv
import os

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

SIGMA2 = 1.0


def load(run):
    hist = np.genfromtxt(os.path.join(run, "history.csv"), delimiter=",", names=True)
    h5 = h5py.File(os.path.join(run, "results.h5"), "r")
    return hist, h5


def curve(hist, width=0.05, height=0.1, confine_end=1.0):
    """q/sigma2 against eps11. During the confining stage (t <= 1) the top is under the
    pressure sigma2, so q = 0 there; afterwards sigma1 = top reaction / width."""
    eps11 = -hist["top_uy"] / height  # compression positive
    sigma1 = -hist["top_fy"] / width  # compression positive, reference width (small strain)
    q = (sigma1 - SIGMA2) / SIGMA2
    q[hist["time"] <= confine_end + 1e-12] = 0.0
    return np.concatenate([[0.0], eps11]), np.concatenate([[0.0], q])


def increment_at(h5, hist, eps_target, height=0.1):
    keys = sorted(h5["increments"].keys())
    eps = {int(r["increment"]): -r["top_uy"] / height for r in hist}
    best = min(keys, key=lambda k: abs(eps.get(int(k), 1e9) - eps_target))
    return best, eps[int(best)]


def band_width(h5, key, nx, ny, width=0.05, height=0.1):
    """Width of the band from the plastic-strain profile across its central part."""
    g = h5["increments"][key]["gauss"]
    k = g["equivalent_plastic_strain"][()]
    pos = h5["gauss"]["position"][()]
    element = np.sqrt(width * height / (nx * ny))
    sel = k > 0.1 * k.max()
    pts, w = pos[sel], k[sel]
    c = (pts * w[:, None]).sum(0) / w.sum()
    evals, evecs = np.linalg.eigh(np.cov((pts - c).T, aweights=w))
    d = evecs[:, -1]
    normal = np.array([-d[1], d[0]])
    along = (pts - c) @ d
    half = 0.25 * (along.max() - along.min())
    # Central strip of the band, away from where it meets the boundaries.
    t = (pos - c) @ d
    n = (pos - c) @ normal
    strip = (np.abs(t) < half) & (np.abs(n) < 4 * element)
    ws, ns = k[strip], n[strip]
    mean = (ws * ns).sum() / ws.sum()
    std = np.sqrt((ws * (ns - mean) ** 2).sum() / ws.sum())
    angle = np.degrees(np.arctan2(abs(d[1]), abs(d[0])))
    return np.sqrt(12.0) * std, element, angle, int(strip.sum())


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", nargs="+", required=True)
    ap.add_argument("--img", required=True)
    ap.add_argument("--csv", required=True)
    a = ap.parse_args()
    os.makedirs(a.img, exist_ok=True)
    rows = []
    fig, ax = plt.subplots(figsize=(5, 3.5))
    maps = []
    for run in a.runs:
        name = os.path.basename(os.path.normpath(run))
        nx, ny = (int(v) for v in name.split("x"))
        hist, h5 = load(run)
        e, q = curve(hist)
        ax.plot(100 * e, q, label=f"{name} Q8")
        k3, e3 = increment_at(h5, hist, 0.03)
        kend = sorted(h5["increments"].keys())[-1]
        bw, el, angle, n_in = band_width(h5, kend, nx, ny)
        rows.append({"mesh": name, "element_size": f"{el:.6g}", "band_width": f"{bw:.6g}",
                     "band_width_over_element": f"{bw / el:.3f}", "band_angle_deg": f"{angle:.1f}",
                     "gauss_points_in_strip": int(n_in), "peak_q_over_sigma2": f"{q.max():.4f}",
                     "final_q_over_sigma2": f"{q[-1]:.4f}"})
        maps.append((name, h5, [(k3, e3), (kend, -hist["top_uy"][-1] / 0.1)]))
    ax.set_xlabel(r"$\varepsilon_{11}$ (%) (compression positive)")
    ax.set_ylabel(r"$q/\sigma_2$")
    ax.legend()
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(a.img, "fem-softening-curves.png"), dpi=150)
    plt.close(fig)

    fig, axes = plt.subplots(1, 2 * len(maps), figsize=(3 * 2 * len(maps), 4.5))
    i = 0
    for name, h5, moments in maps:
        pos = h5["gauss"]["position"][()]
        for key, eps in moments:
            j2 = h5["increments"][key]["gauss"]["strain_deviator_J2"][()]
            ax = axes[i]
            sc = ax.scatter(pos[:, 0], pos[:, 1], c=np.sqrt(j2), s=4 if "16x32" in name else 12,
                            cmap="viridis", marker="s")
            ax.set_aspect("equal")
            ax.set_title(f"{name}, $\\varepsilon_{{11}}$ = {100 * eps:.1f} %", fontsize=9)
            ax.set_xticks([])
            ax.set_yticks([])
            fig.colorbar(sc, ax=ax, shrink=0.7, label=r"$\sqrt{J_2(e)}$")
            i += 1
    fig.tight_layout()
    fig.savefig(os.path.join(a.img, "fem-softening-maps.png"), dpi=150)
    plt.close(fig)
    with open(a.csv, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)
    for r in rows:
        print(r)


if __name__ == "__main__":
    main()
