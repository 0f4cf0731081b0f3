"""``latticeweld`` command line: ``latticeweld paper --out DIR``, ``latticeweld benchmark ...``."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="latticeweld", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("paper", help="reproduce the paper's §4 simulations (CSV + Fig. 5/6-style plots)")
    p.add_argument("--out", required=True, help="output directory")
    p.add_argument(
        "--variant", choices=["paper", "tuned"], default="paper", help="controller (default: paper)"
    )
    args = parser.parse_args(argv)
    if args.command == "paper":
        from .paper import reproduce

        if args.out.strip() == "":
            parser.error("invalid --out = '': give an output directory")
        try:
            written = reproduce(Path(args.out), args.variant)
        except OSError as exc:
            print(
                f"latticeweld paper: cannot write to --out {args.out}: {exc.strerror or exc}", file=sys.stderr
            )
            return 2
        for name, path in written.items():
            print(f"wrote {name}: {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
