"""The ``stt`` command line: ``synthesize``, ``verify``, ``simulate``, ``table``, ``compare``.

Exit codes: 0 success; 1 a result that does not hold (a failed certificate, an
infeasible synthesis, a refused log); 2 bad input (config or arguments).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from . import methods
from .config import ConfigError
from .errors import LogError, SynthesisError

__all__ = ["main"]


def _scenario(args):
    from .api import load_scenario

    return load_scenario(args.config)


def _cmd_synthesize(args) -> int:
    from .api import synthesize

    stats = synthesize(_scenario(args), method=args.method, out=args.out).stats
    keys = ("status", "iterations", "solve_time_s", "n_constraints")
    print(f"{args.method}: wrote {args.out} (" + ", ".join(f"{k}={stats[k]}" for k in keys if k in stats) + ")")
    return 0


def _cmd_verify(args) -> int:
    from .api import certify

    cert = certify(_scenario(args), args.tube, out=args.out)
    for name, cond in cert.conditions.items():
        mark = "pass" if cond.passed else "FAIL"
        print(f"{mark:4s}  {name:24s} worst={cond.worst:+.6g}" + (f" at t={cond.when_s:.4f}s" if cond.when_s is not None else ""))
    print(f"certificate: {'PASSED' if cert.passed else 'FAILED'} -> {args.out}")
    return 0 if cert.passed else 1


def _cmd_simulate(args) -> int:
    from .api import simulate

    method = args.method or Path(args.tube).stem
    log = simulate(_scenario(args), args.tube, saturated=args.saturated, method=method, out=args.out)
    print(f"{method}: {len(log.t)} samples, status {log.status}, max|u| = {abs(log.u).max(axis=0).round(4).tolist()} -> {args.out}")
    for ev in log.events:
        print(f"event: {ev['kind']} at t={ev['t']:.4f}s axis {ev['axis']} (e={ev['e']:+.4f})")
    return 0


def _parse_logs(items) -> dict:
    logs = {}
    for item in items:
        if "=" in item:
            name, path = item.split("=", 1)
        else:
            name, path = Path(item).stem, item
        logs[name] = path
    return logs


def _cmd_table(args) -> int:
    from .api import tabulate

    table = tabulate(_parse_logs(args.logs), csv=args.csv, tex=args.tex)
    print(table.to_string(index=False))
    return 0


def _cmd_compare(args) -> int:
    from .compare import compare_logs, format_comparison

    result = compare_logs(args.logs)
    for warning in result.warnings:
        print(f"warning: {warning}", file=sys.stderr)
    print(format_comparison(result, args.format))
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="stt", description="Actuator-aware spatiotemporal tubes: synthesis, certificate, simulation, effort.")
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("synthesize", help="synthesize a tube (stt-tube/1 JSON)", description="Synthesize a tube for the config's task.")
    p.add_argument("--config", required=True, help="YAML config (see config/config.yaml)")
    p.add_argument("--method", required=True, choices=methods.names(),
                   help="a registered tube method (proposed: the paper's NLP; das: the Das et al. Z3 baseline)")
    p.add_argument("--out", required=True, help="tube JSON to write")
    p.set_defaults(func=_cmd_synthesize)

    p = sub.add_parser("verify", help="certify a tube for all t", description="All-t certificate of a tube; exit 1 when a condition fails.")
    p.add_argument("--config", required=True)
    p.add_argument("--tube", required=True, help="stt-tube/1 JSON")
    p.add_argument("--out", required=True, help="certificate JSON to write")
    p.set_defaults(func=_cmd_verify)

    p = sub.add_parser("simulate", help="track a tube with the PPC and write an MCAP log", description="Simulate the PPC on the config's system model (system.model).")
    p.add_argument("--config", required=True)
    p.add_argument("--tube", required=True)
    p.add_argument("--out", required=True, help="MCAP log to write")
    p.add_argument("--saturated", action="store_true", help="use the saturated law -u_max (2/pi) arctan(K eps) instead of -K eps")
    p.add_argument("--method", help="label stored in the log (default: the tube file's stem)")
    p.set_defaults(func=_cmd_simulate)

    p = sub.add_parser("table", help="effort table from MCAP logs", description="min / max / sum of squares per input from logs.")
    p.add_argument("logs", nargs="+", help="LABEL=LOG.mcap (or LOG.mcap, labelled by its stem)")
    p.add_argument("--csv", required=True, help="effort CSV to write")
    p.add_argument("--tex", help="also write the LaTeX table")
    p.set_defaults(func=_cmd_table)

    p = sub.add_parser("compare", help="compare MCAP logs side by side", description="Effort, output deviation, events and config differences of logs.")
    p.add_argument("logs", nargs="+", help="two or more MCAP logs; ratios are to the first")
    p.add_argument("--format", choices=["table", "csv", "json"], default="table")
    p.set_defaults(func=_cmd_compare)
    return parser


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except ConfigError as exc:
        print(f"stt {args.command}: config error: {exc}", file=sys.stderr)
        return 2
    except (SynthesisError, LogError) as exc:
        print(f"stt {args.command}: error: {exc}", file=sys.stderr)
        return 1
    except (ValueError, FileNotFoundError) as exc:
        print(f"stt {args.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
