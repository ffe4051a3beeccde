"""Our campaign beside the paper's Table 2 (the table in docs/reproduction.md).

    python benchmarks/reproduction_table.py [results/] [results/centred/]

Reads summary.csv of the default campaign and, if given, of the centred-frame campaign,
and prints one Markdown table with the paper's best fitness, path length and time.
"""

from __future__ import annotations

import csv
import sys
from pathlib import Path

# The paper's Table 2: scenario, algorithm, best fitness, path length (m), convergence time (s).
PAPER = """\
1 IPSOBOA 623.20 997.12 1.01
1 BOA 634.40 1014.57 1.72
1 IBOA 642.10 1022.38 1.28
1 HPSBA 766.34 1088.26 1.65
1 HPSOBOA 747.81 1008.28 2.03
1 PSO 744.13 1066.11 1.69
2 IPSOBOA 751.06 970.55 1.17
2 BOA 881.15 1381.91 2.04
2 IBOA 855.19 1360.90 1.65
2 HPSBA 1267.44 1763.38 1.96
2 HPSOBOA 918.64 1230.01 2.34
2 PSO 1199.90 1715.16 2.10
3 IPSOBOA 667.88 943.54 1.32
3 BOA 960.88 1522.02 2.38
3 IBOA 764.67 1219.24 1.96
3 HPSBA 882.66 1142.87 2.82
3 HPSOBOA 718.39 951.30 2.70
3 PSO 1145.77 1581.67 2.51
"""


def load(folder: Path) -> dict:
    with open(folder / "summary.csv", newline="", encoding="utf-8") as f:
        return {(r["scenario"], r["algorithm"]): r for r in csv.DictReader(f)}


def main() -> None:
    folders = [Path(a) for a in sys.argv[1:]] or [Path("results")]
    ours = load(folders[0])
    centred = load(folders[1]) if len(folders) > 1 else None
    head = ["scenario", "algorithm", "paper best fitness", "ours best cost", "paper path (m)",
            "ours length of best (m)", "ours feasible", "ours mean cost", "paper time (s)", "ours mean s"]
    if centred:
        head += ["centred best cost", "centred length of best (m)", "centred feasible"]
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    for line in PAPER.splitlines():
        num, alg, fit, length, secs = line.split()
        key = (f"static-{num}", alg.lower())
        r = ours[key]
        cells = [key[0], key[1], fit, f"{float(r['best']):.2f}", length, f"{float(r['best_length']):.0f}",
                 r["feasible"], f"{float(r['mean']):.0f}", secs, f"{float(r['mean_seconds']):.2f}"]
        if centred:
            c = centred[key]
            cells += [f"{float(c['best']):.2f}", f"{float(c['best_length']):.0f}", c["feasible"]]
        print("| " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
