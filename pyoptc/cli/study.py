"""``pyoptc study STUDY.yaml --out DIR [--workers N] [--scheduler tcp://HOST:PORT]``: run a study.

The study file (pyoptc.studies.Study) is a base problem and a sweep; every problem is solved with
pyoptc.studies.solve_many, on a local process pool or on a Dask cluster, into DIR (solutions,
results.csv). Re-running the same command resumes: what is done is skipped. Exit status 0 when
every problem is solved, 1 when some failed (see DIR/results.csv), 2 on bad input. ``--compile``
and ``--cache-dir`` compile the NLP blocks (a study file may not ask for that). (``pyoptc
batch`` is its old name, kept with a warning.) This module parses the command line and prints;
the solving is pyoptc.studies', and it must not schedule or write results itself.
"""
from __future__ import annotations

import warnings


def register(subparsers, parents) -> None:
    """Add the ``study`` subcommand (and its old name ``batch``) to the ``pyoptc`` command's sub-parsers."""
    p = subparsers.add_parser(
        "study", aliases=["batch"], parents=parents, help="solve every problem of a study (a base problem and a sweep) into a folder",
        description=__doc__.split("\n\n")[1].replace("\n", " "))
    p.add_argument("study", help="study file (.yaml or .json)")
    p.add_argument("--out", required=True, help="output folder (solutions/, results.csv); resumed if it exists")
    p.add_argument("--workers", type=int, help="worker processes of the local pool (default: one per core)")
    p.add_argument("--scheduler", help="address of a Dask scheduler, e.g. tcp://10.0.0.5:8786 (needs dask.distributed)")
    p.add_argument("--retry-failed", action="store_true", help="solve again the problems recorded as failed")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--compile", action="store_true",
                   help="compile the NLP blocks to C (cached per robot; a study file may not ask for it)")
    p.add_argument("--cache-dir", help="folder of the compiled blocks (default $PYOPTC_CACHE or ~/.cache/pyoptc/ocp)")
    p.set_defaults(func=run)


def run(args) -> int:
    from ..studies.runner import solve_many
    from ..studies.store import load_rows
    from ..studies.study import Study

    if args.command == "batch":
        warnings.warn("'pyoptc batch' is now 'pyoptc study' (same arguments)", FutureWarning, stacklevel=1)
    if args.workers is not None and (args.workers < 1 or args.scheduler):
        raise ValueError("--workers must be >= 1 and sizes the local pool (not with --scheduler)")
    study = Study.load(args.study)
    ids, problems, params = study.problems()
    local = {k: v for k, v in (("compile", args.compile or None), ("cache_dir", args.cache_dir)) if v is not None}
    for problem in problems:  # (the command line's choice: a file may not reach the compiler or the loader)
        problem.solver_options = {**problem.solver_options, **local}
    client = executor = None
    if args.scheduler:
        try:
            from dask.distributed import Client
        except ImportError:
            raise ValueError('--scheduler needs dask.distributed: pip install "dask[distributed]"') from None
        client = Client(args.scheduler)
        executor = client.get_executor()
    try:
        results = list(solve_many(problems, ids, executor=executor, out=args.out, progress=not args.no_progress,
                                  params=params, retry_failed=args.retry_failed, workers=args.workers))
    finally:
        if client is not None:
            client.close()
    rows = {row["id"]: row for row in load_rows(args.out)}
    failed = [rows[i] for i in ids if not rows[i]["success"]]
    solved = sum(bool(r.success) for r in results)
    print(f"{len(problems)} problems: {solved} of the {len(results)} attempted in this run succeeded, "
          f"{len(problems) - len(results)} done before; {len(failed)} failed in all; table: {args.out}/results.csv")
    for row in failed[:10]:
        print(f"  {row['id']}: {row['status']}: {(row['error'] or '').strip().splitlines()[-1:]}")
    return 1 if failed else 0
