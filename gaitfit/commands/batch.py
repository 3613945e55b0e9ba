"""gaitfit batch: fit every runner of a manifest on Dask distributed.

OUT/runners/NAME/profile.json and result.json per runner; OUT/results.parquet and
OUT/results.csv with laws, intervals, fit quality and timings. Run it again with the same
OUT to finish what an interrupted run left: finished runners whose inputs and settings are
unchanged are skipped. A runner that fails is reported in the table; the others go on.
"""
from __future__ import annotations

HELP = "fit many runners from a manifest (TOML or CSV) on a Dask cluster: resumable, one profile each plus a table"


def add_arguments(p):
    from gaitfit.checks import number_in
    p.add_argument("manifest", help="manifest file (.toml or .csv; see gaitfit.io.manifest)")
    p.add_argument("--out", required=True, help="results folder (reused: finished runners are skipped)")
    p.add_argument("--scheduler", metavar="ADDRESS", help="an existing Dask scheduler (e.g. tcp://host:8786); "
                                                         "default: a LocalCluster of processes")
    p.add_argument("--workers", type=number_in(1, 1024, kind=int),
                   help="LocalCluster worker processes (default: the CPU count, at most 4)")
    p.add_argument("--xla-threads", type=number_in(1, 1024, kind=int), default=1,
                   help="XLA threads per worker process (default 1)")
    p.add_argument("--no-compile-cache", action="store_true", help="do not use JAX's persistent compilation cache")


def run(args) -> int:
    from gaitfit.batch import run_batch
    from gaitfit.batch import USABLE_STATUSES
    from gaitfit.compile_cache import cache_dir
    from gaitfit.io.manifest import load_manifest

    from gaitfit.atomic import FOLDER, check_outputs

    check_outputs(args, out=FOLDER)
    rows = load_manifest(args.manifest)
    if args.scheduler:                     # before any work: nothing listening is a clean error at once
        from gaitfit.batch import check_scheduler
        check_scheduler(args.scheduler)
    cache = None if args.no_compile_cache else cache_dir()
    results = run_batch(rows, args.out, scheduler=args.scheduler, n_workers=args.workers, threads=args.xla_threads,
                        cache=None if cache is None else str(cache))
    bad = [r for r in results if r["status"] not in USABLE_STATUSES]
    print(f"{len(results) - len(bad)} of {len(results)} runners fitted -> {args.out}/results.parquet, results.csv")
    for r in bad:
        print(f"  {r['runner']}: {r['status']}: {r.get('message', '')}")
    return 0 if not bad else 1
