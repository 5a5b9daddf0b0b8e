"""One row of bench/couple/hill_mandel.sh: the Hill-Mandel gap of a femdem run's history.csv.

    hill_mandel_summary.py --header
    hill_mandel_summary.py HISTORY.csv INERTIAL_NUMBER NOMINAL_INCREMENTS START

START is the run's start (seconds since the epoch): wall_s is the time from it to now.

The gaps are (sum work_macro - sum work_rev) / |sum work_rev| over the whole run, over the
increments up to the peak of q/sigma2, and for the first increment alone (where the REVs'
response bends most within one increment: the trapezoid's share).
"""
import csv
import sys
import time

COLUMNS = ("inertial_number,nominal_increments,increments,wall_s,peak_q_over_s2,peak_eps11,"
           "gap_run,gap_to_peak,gap_first_increment")


def gap(rows):
    macro = sum(float(r["work_macro"]) for r in rows)
    rev = sum(float(r["work_rev"]) for r in rows)
    return (macro - rev) / abs(rev)


def main(argv):
    if argv[1:] == ["--header"]:
        print(COLUMNS)
        return
    history, inertial, nominal, start = argv[1:5]
    wall = time.time() - float(start)
    rows = list(csv.DictReader(open(history)))[1:]  # row 0: the initial state
    q = [float(r["q_over_s2"]) for r in rows]
    peak = q.index(max(q))
    print(f"{inertial},{nominal},{len(rows)},{wall:.1f},{q[peak]:.4f},"
          f"{float(rows[peak]['eps11']):.5f},{gap(rows):.4f},{gap(rows[:peak + 1]):.4f},"
          f"{gap(rows[:1]):.4f}")


if __name__ == "__main__":
    main(sys.argv)
