"""Bar chart of a tangent_newton.csv (bench/couple/tangent_newton.sh): for every tangent x Newton
strategy, the run's seconds split into DEM, tangent, FEM and I/O, with the axial strain reached
and the Newton iterations per increment written on the bar.

    plot_tangent_newton.py CSV PNG [TITLE]

The DEM and tangent parts are the REV calls' wall seconds (rev_s) shared in the ratio of their
thread seconds (dem_thread_s : tangent_thread_s).
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

path, png = sys.argv[1], sys.argv[2]
title = sys.argv[3] if len(sys.argv) > 3 else path
rows = list(csv.DictReader(open(path)))
labels, parts, notes = [], [], []
for r in rows:
    v = {k: float(r[k]) for k in ("rev_s", "dem_thread_s", "tangent_thread_s", "fem_s", "io_s")}
    threads = v["dem_thread_s"] + v["tangent_thread_s"]
    dem = v["rev_s"] * v["dem_thread_s"] / threads if threads > 0 else 0.0
    tangent = v["rev_s"] - dem
    labels.append(f"{r['tangent']}\n{r['strategy']}")
    parts.append((dem, tangent, max(v["fem_s"], 0.0), v["io_s"]))
    start = float(r.get("eps11_start") or 0.0)
    reached = 100 * (float(r["eps11_reached"]) - start) if int(r["increments"]) > 0 else 0.0
    notes.append(f"{r['outcome']}\n+{reached:.3f} %\n{r['iterations_per_increment']} it/inc"
                 f"\n{r['cuts']} cuts")
fig, ax = plt.subplots(figsize=(1.3 * len(rows) + 2, 4.8))
bottom = [0.0] * len(rows)
for k, (name, colour) in enumerate([("DEM", "tab:blue"), ("tangent", "tab:orange"),
                                    ("FEM", "tab:green"), ("I/O", "tab:gray")]):
    heights = [p[k] for p in parts]
    ax.bar(range(len(rows)), heights, bottom=bottom, color=colour, label=name)
    bottom = [b + h for b, h in zip(bottom, heights)]
# The whole process (REV preparation, the unfinished increment of a run stopped by its time
# limit), where the CSV has it: an outline.
process = [float(r.get("process_s") or 0.0) for r in rows]
if any(process):
    ax.bar(range(len(rows)), process, fill=False, edgecolor="black", linestyle="--",
           label="whole process")
    bottom = [max(b, p) for b, p in zip(bottom, process)]
for i, note in enumerate(notes):
    ax.text(i, bottom[i], note, ha="center", va="bottom", fontsize=7)
ax.set_xticks(range(len(rows)), labels, fontsize=8)
ax.set_ylabel("seconds (increments only)")
ax.set_ylim(0, 1.35 * max(bottom + [1.0]))
ax.set_title(title, fontsize=9)
ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
fig.tight_layout()
fig.savefig(png, dpi=110)
print(f"wrote {png}")
