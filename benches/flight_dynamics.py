"""The aircraft presets flown on JSBSim (`antroute fly --dynamics`): per scenario, turn model
(eq. 3 or a level turn) and safety margin (0, 50, 100 m), the flown cross-track error and
clearance, as the table of docs/flight-dynamics.md (the reproduction's section 12 flies the same).

    .venv/bin/python benches/flight_dynamics.py [--out docs/flight-dynamics-table.md]
"""

from __future__ import annotations

import argparse
import time

from antroute.experiments.reproduce_dynamics import TABLE_HEADER, dynamics_rows, table_rows


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", help="also write the table to this file")
    args = p.parse_args()
    start = time.perf_counter()
    rows = dynamics_rows()
    lines = ["| " + " | ".join(TABLE_HEADER) + " |", "|" + "---|" * len(TABLE_HEADER)]
    lines += ["| " + " | ".join(row) + " |" for row in table_rows(rows)]
    lines.append("")
    lines.append(f"{len(rows)} flights in {time.perf_counter() - start:.0f} s")
    text = "\n".join(lines)
    print(text)
    if args.out:
        with open(args.out, "w", encoding="utf-8") as f:
            f.write(text + "\n")


if __name__ == "__main__":
    main()
