"""The platform master's linux64 trace against the project's own master (`lugre-servo paper`, through
the `fmi` importer) of the same case: every signal both record must be equal bit for bit, so that
the platform comparisons measure the binaries, not a different master.

Usage: python platform_master_vs_paper.py PAPER_CSV PLATFORM_MASTER_CSV (exit status 1 on a difference).
"""

import csv
import sys

# The paper trace's column, the platform master's.
PAIRS = [("x", "plant.x"), ("v", "plant.v"), ("a", "plant.a"), ("F", "plant.F"), ("z", "plant.z"),
         ("u", "controller.u"), ("F_hat", "controller.F_hat"), ("z_hat", "controller.z_hat"),
         ("theta1_hat", "controller.theta1_hat"), ("theta2_hat", "controller.theta2_hat"),
         ("M_hat", "controller.M_hat")]


def main():
    paper = list(csv.DictReader(open(sys.argv[1])))
    trace = list(csv.DictReader(open(sys.argv[2])))
    if len(paper) != len(trace):
        print("platform master vs paper: %d points against %d" % (len(trace), len(paper)))
        return 1
    bad = 0
    for p, q in PAIRS:
        differing = sum(1 for r, s in zip(paper, trace) if float(r[p]) != float(s[q]))
        if differing:
            print("platform master vs paper: %s differs at %d points" % (q, differing))
            bad = 1
    if not bad:
        print("platform master vs paper (%s): %d signals bit-identical over %d points"
              % (sys.argv[2], len(PAIRS), len(paper)))
    return bad


if __name__ == "__main__":
    sys.exit(main())
