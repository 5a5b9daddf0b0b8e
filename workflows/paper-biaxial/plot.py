#!/usr/bin/env python3
"""Fig. 5 (macro q/sigma2 and eps_v vs eps11, FEMxDEM against the single REV) and Fig. 7
(principal stresses of two Gauss points vs eps11) of the paper, from a `femdem run` folder."""
import csv
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def read(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


def main(out):
    h = read(f"{out}/history.csv")
    r = read(f"{out}/rev-biaxial.csv")
    g = read(f"{out}/gauss.csv")
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    ax[0].plot(100 * h["eps11"][1:], h["q_over_s2"][1:], "o-", ms=3, label="FEMxDEM (macro)")
    ax[0].plot(100 * r["eps11"], r["q_over_s2"], "-", label="single REV (dem-run)")
    ax[0].set_xlabel(r"$\varepsilon_{11}$ (%)")
    ax[0].set_ylabel(r"$q/\sigma_2$")
    ax[0].legend()
    ax[1].plot(100 * h["eps11"][1:], 100 * h["epsv"][1:], "o-", ms=3, label="FEMxDEM (macro)")
    ax[1].plot(100 * r["eps11"], 100 * r["epsv"], "-", label="single REV (dem-run)")
    ax[1].set_xlabel(r"$\varepsilon_{11}$ (%)")
    ax[1].set_ylabel(r"$\varepsilon_v$ (%) (contraction positive)")
    ax[1].legend()
    fig.suptitle("Biaxial test: FEMxDEM vs single REV (paper Fig. 5)")
    fig.tight_layout()
    fig.savefig(f"{out}/fig5.png", dpi=120)

    # Fig. 7: the Gauss point with the lowest final cemented fraction (in the band) and the one
    # with the highest (outside it).
    last = g["increment"] == g["increment"].max()
    key = lambda m: (g["element"][m].astype(int), g["point"][m].astype(int))
    els, pts = key(last)
    cem = g["cemented_fraction"][last]
    sigma2 = h["sigma1"][-1] / h["sigma1_over_s2"][-1]
    fig, ax = plt.subplots(figsize=(6, 4))
    for idx, label in ((int(np.argmin(cem)), "in the band"), (int(np.argmax(cem)), "outside")):
        m = (g["element"] == els[idx]) & (g["point"] == pts[idx])
        for s, style in (("s1", "-"), ("s2", "--")):
            ax.plot(100 * g["eps11"][m], g[s][m] / sigma2, style,
                    label=f"element {els[idx]} point {pts[idx]} ({label}): {s}")
    ax.set_xlabel(r"$\varepsilon_{11}$ (%)")
    ax.set_ylabel(r"principal stress / $\sigma_2$ (compression positive)")
    ax.legend(fontsize=7)
    ax.set_title("Principal stresses at two Gauss points (paper Fig. 7)")
    fig.tight_layout()
    fig.savefig(f"{out}/fig7.png", dpi=120)
    i = int(np.argmax(h["q_over_s2"]))
    j = int(np.argmax(r["q_over_s2"]))
    print(f"{out}: FEMxDEM peak q/s2 = {h['q_over_s2'][i]:.4f} at eps11 = {h['eps11'][i]:.4f}; "
          f"single REV peak q/s2 = {r['q_over_s2'][j]:.4f} at eps11 = {r['eps11'][j]:.4f}; "
          f"{int(h['increment'][-1])} increments, {int(h['newton_iterations'].sum())} Newton "
          f"iterations, {h['wall_s'][-1]:.1f} s")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "out-quick")
