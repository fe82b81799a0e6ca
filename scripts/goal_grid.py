"""Write a grid of goals over the paper's workspace as CSV (for the heatmap figure).

python scripts/goal_grid.py --step 0.25 --out runs/goal_grid.csv
"""

import argparse
from pathlib import Path

import numpy as np


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--step", type=float, default=0.25, help="grid spacing (m)")
    p.add_argument("--out", type=Path, default=Path("runs/goal_grid.csv"))
    args = p.parse_args()
    if not 0.01 <= args.step <= 4:
        raise SystemExit("--step must be in [0.01, 4] m")
    xs = np.arange(0.0, 4.0 + 1e-9, args.step)
    ys = np.arange(-4.0, 4.0 + 1e-9, args.step)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    with args.out.open("w") as f:
        f.write("x,y\n")
        for x in xs:
            for y in ys:
                f.write(f"{x:.4f},{y:.4f}\n")
    print(f"{args.out}: {xs.size * ys.size} goals")


if __name__ == "__main__":
    main()
