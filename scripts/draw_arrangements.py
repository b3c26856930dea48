"""Draw the shipped muscle arrangements (docs/arrangements.png by default)."""

from __future__ import annotations

import argparse
from pathlib import Path


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    default = Path(__file__).resolve().parents[1] / "docs" / "arrangements.png"
    parser.add_argument("--out", type=Path, default=default, help="PNG to write")
    args = parser.parse_args(argv)
    from biped_hill.figures import fig_arrangements
    from biped_hill.model import load_robot

    fig_arrangements(load_robot()).savefig(args.out, dpi=90)
    print(f"written to {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
