"""``pyltpda exercise``: both roles in one command, or ``generate`` / ``analyse`` / ``update`` /
``verify`` / ``montecarlo`` separately."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

__all__ = ["add_command"]


def _gen_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--seed", type=int, default=1, help="seeds the truth and the noise (default 1)")
    p.add_argument("--days", type=int, default=4, help="schedule length, >= 4 (default 4)")
    p.add_argument("--duration", type=float, default=1.0,
                   help="scale of the noise-only days (1: 40 000 s noise day, 100 000 s long run)")
    p.add_argument("--noise", default="2016", help="LPF noise configuration: 2016 or 2018")
    p.add_argument("--realistic", action="store_true",
                   help="add model mismatch the analysis lacks (S12 cross-talk, longer delays, "
                        "a weak actuation nonlinearity)")
    p.add_argument("--exercise", help="the exercise's name (default seed<SEED>)")


def _ana_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--nsamples", type=int, default=2500, help="MCMC samples per chain (default 2500)")
    p.add_argument("--chains", type=int, default=2, help="MCMC chains (default 2)")
    p.add_argument("--no-mcmc", action="store_true", help="stop after the linearised fit")


def _progress(args: argparse.Namespace) -> Any:
    return False if getattr(args, "quiet", False) else None


def _print_summary(s: dict[str, Any]) -> None:
    print(f"exercise {s['exercise']} ({s['method']}):")
    for name, r in s["parameters"].items():
        extra = "" if r["pull"] is None else f"  true {r['true']:.6g}  pull {r['pull']:+.2f}"
        print(f"  {name:18s} {r['estimate']:.8g} ± {r['sigma']:.3g}  (CRB {r['crb']:.3g}, "
              f"σ/CRB {r['sigma_over_crb']:.3f}){extra}")
    dg = s["delta_g"]
    line = f"  Δg {dg['band'][0] * 1e3:g}–{dg['band'][1] * 1e3:g} mHz: {dg['level'] * 1e15:.2f} fm s^-2 Hz^-1/2"
    if "max_deviation" in dg:
        line += f" (injected {dg['true_level'] * 1e15:.2f}; largest deviation {100 * dg['max_deviation']:.1f} %)"
    print(line)
    if "rebuild" in s:
        print(f"  rebuild in a second process: {'agrees' if s['rebuild']['agree'] else 'DIFFERS'}")


def _run(args: argparse.Namespace) -> int:
    import time

    from pyltpda.exercise.run import run_exercise

    t = time.perf_counter()
    res = run_exercise(args.output, seed=args.seed, days=args.days, duration=args.duration,
                       noise=args.noise, realistic=args.realistic, repository=args.repository,
                       truth_store=args.truth, exercise=args.exercise, nsamples=args.nsamples,
                       chains=args.chains, mcmc=not args.no_mcmc,
                       deliveries="full" if args.full_only else "both", progress=_progress(args))
    _print_summary(res.summary)
    print(f"report: {res.report}  ({time.perf_counter() - t:.0f} s)")
    rb = res.summary.get("rebuild")
    return 0 if rb is None or rb["agree"] else 1


def _generate(args: argparse.Namespace) -> int:
    from pyltpda.exercise.generation import generate

    g = generate(args.repository, args.truth, seed=args.seed, exercise=args.exercise, days=args.days,
                 duration=args.duration, noise=args.noise, realistic=args.realistic,
                 delivery=args.delivery, progress=_progress(args))
    print(f"exercise {g.exercise}: {len(g.deliveries)} day deliveries ({args.delivery}); truth sealed "
          f"(sha256:{g.commitment})")
    return 0


def _update(args: argparse.Namespace) -> int:
    from pyltpda.exercise.deliveries import update

    up = update(args.repository, args.exercise, results_repository=args.results_repository,
                progress=_progress(args))
    print(f"exercise {args.exercise}: {len(up.superseded)} results rebuilt on the full telemetry "
          f"({len(up.replaced_inputs)} quick-stream inputs replaced); superseded:")
    for old, new in up.superseded.items():
        print(f"  {old} -> {new}")
    return 0


def _analyse(args: argparse.Namespace) -> int:
    from pyltpda.exercise.analysis import analyse
    from pyltpda.exercise.report import summary, write_report
    from pyltpda.exercise.run import rebuild_in_subprocess, unblind

    if args.unblind and not args.truth:
        print("error: --unblind needs --truth (where the generator sealed the truth)", file=sys.stderr)
        return 2
    a = analyse(args.repository, args.exercise, results_repository=args.results_repository,
                nsamples=args.nsamples, chains=args.chains, seed=args.seed, mcmc=not args.no_mcmc,
                progress=_progress(args))
    out = Path(args.output)
    out.mkdir(parents=True, exist_ok=True)
    rb = None if args.no_rebuild else rebuild_in_subprocess(args.results_repository or args.repository,
                                                           args.exercise, out)
    truth = unblind(args.truth, a) if args.unblind else None
    s = summary(a, truth, rebuild=rb)
    write_report(out, a, truth, s)
    _print_summary(s)
    return 0 if rb is None or rb["agree"] else 1


def _verify(args: argparse.Namespace) -> int:
    from pyltpda.exercise.run import verify_results

    res = verify_results(args.repository, args.exercise, superseded=args.all)
    text = json.dumps(res, indent=2)
    if args.json:
        Path(args.json).write_text(text)
    for o in res["objects"]:
        print(f"{o['name']}: {o['status']}")
    return 0 if res["agree"] else 1


def _montecarlo(args: argparse.Namespace) -> int:
    from pyltpda.exercise.montecarlo import montecarlo

    res = montecarlo(args.realisations, seed=args.seed, workers=args.workers,
                     scheduler=args.scheduler, duration=args.duration, mcmc_samples=args.nsamples,
                     retries=args.retries, output=args.output, progress=_progress(args))
    print(json.dumps(res.summary(), indent=2))
    return 0


def add_command(sub: argparse._SubParsersAction) -> None:
    """Add ``pyltpda exercise`` to the command line."""
    p = sub.add_parser("exercise", help="the operational exercise: simulate a mission, analyse it "
                       "blind, recover the parameters and Δg (both roles; or one role)")
    p.add_argument("--output", default="exercise-output", help="folder for the report, summary and "
                   "repository (default exercise-output)")
    p.add_argument("--repository", help="repository URL (default: a new SQLite file in --output)")
    p.add_argument("--truth", help="where to seal the truth (default <output>/sealed/truth.db)")
    p.add_argument("--quiet", action="store_true", help="no progress bars")
    p.add_argument("--full-only", action="store_true", help="deliver only the full telemetry (no "
                   "quick-look stream analysed first and rebuilt)")
    _gen_options(p)
    _ana_options(p)
    p.set_defaults(func=_run)
    roles = p.add_subparsers(dest="role")

    g = roles.add_parser("generate", help="the generator: seal a truth, deliver the telemetry")
    g.add_argument("--repository", required=True, help="repository URL (writer)")
    g.add_argument("--truth", required=True, help="sealed store: a file path or a PostgreSQL URL")
    g.add_argument("--quiet", action="store_true", help="no progress bars")
    g.add_argument("--delivery", choices=("both", "quick", "full"), default="both",
                   help="which deliveries of every day: the quick-look stream, the full telemetry, "
                        "or both (default)")
    _gen_options(g)
    g.set_defaults(func=_generate)

    a = roles.add_parser("analyse", help="the analysis: find the telemetry, fit, Δg, submit, report")
    a.add_argument("--repository", required=True, help="repository URL to read the telemetry from")
    a.add_argument("--results-repository", help="URL to submit the results with (default --repository)")
    a.add_argument("--exercise", required=True, help="the exercise's name")
    a.add_argument("--output", default="exercise-output", help="folder for the report and summary "
                   "(default exercise-output)")
    a.add_argument("--seed", type=int, default=1, help="MCMC seed")
    a.add_argument("--unblind", action="store_true", help="read the sealed truth after the analysis")
    a.add_argument("--truth", help="the sealed store (only read with --unblind)")
    a.add_argument("--no-rebuild", action="store_true", help="skip the rebuild in a second process")
    a.add_argument("--quiet", action="store_true", help="no progress bars")
    _ana_options(a)
    a.set_defaults(func=_analyse)

    u = roles.add_parser("update", help="rebuild the current results on the full telemetry (the "
                         "same histories, new inputs); submit them as superseding the quick-look ones")
    u.add_argument("--repository", required=True, help="repository URL with both deliveries and the results")
    u.add_argument("--results-repository", help="URL to submit the results with (default --repository)")
    u.add_argument("--exercise", required=True, help="the exercise's name")
    u.add_argument("--quiet", action="store_true", help="no progress bars")
    u.set_defaults(func=_update)

    v = roles.add_parser("verify", help="rebuild every current result of an exercise from its history")
    v.add_argument("--repository", required=True, help="repository URL holding the submitted results")
    v.add_argument("--exercise", required=True, help="the exercise's name")
    v.add_argument("--json", help="write the result as JSON here")
    v.add_argument("--all", action="store_true", help="also the results the full data superseded")
    v.set_defaults(func=_verify)

    m = roles.add_parser("montecarlo", help="repeat generate + analyse with independent seeds on Dask")
    m.add_argument("--realisations", type=int, default=10, help="independent generate + analyse runs "
                   "(default 10)")
    m.add_argument("--seed", type=int, default=1000, help="first seed (realisation k uses seed + k)")
    m.add_argument("--workers", type=int, default=2, help="LocalCluster workers (default 2)")
    m.add_argument("--scheduler", help="an existing Dask scheduler, tcp://host:port")
    m.add_argument("--duration", type=float, default=1.0, help="scale of every day's length (default 1.0)")
    m.add_argument("--nsamples", type=int, default=0, help="MCMC samples per realisation (0: none)")
    m.add_argument("--retries", type=int, default=2, help="retries of a failed realisation (default 2)")
    m.add_argument("--output", help="folder for montecarlo.json and the pull histograms")
    m.add_argument("--quiet", action="store_true", help="no progress bars")
    m.set_defaults(func=_montecarlo)
