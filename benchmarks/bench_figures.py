"""The figure jobs of the default study, timed figure by figure: prints tables, asserts nothing.

Each job (``sobol_figures`` and ``sobol_time_figures`` of each tyre model, ``paper_figures``) runs
its script (workflow/scripts/) with the inputs and params of its rule, on the tables of a finished
study, in a fresh interpreter of its own.
Times are CPU seconds (user + system), which a loaded machine inflates less than wall time:

- cold: that interpreter's, start to end: start-up (the imports) and one run of the job;
- work: the job run again in the same interpreter, the least of ``--repeat`` runs;
  each job runs in ``--runs`` fresh interpreters, and each time is the least over them;
- start-up: cold - work;
- per figure: build (from the end of the previous figure, the first one's tables read) and save
  (``savefig``: draw and PNG encoding), least of the repeats, and the PNG's size.

With ``--baseline REV`` the same is measured on the code of git revision REV (exported to a
temporary directory), and the ratios baseline / this tree are printed: before and after in one
command. The figures are written to a temporary directory (or ``--out``), never into the study.

    python benchmarks/bench_figures.py                                # this tree, results/lajqi2012
    python benchmarks/bench_figures.py --baseline 155a507             # against the code before
    python benchmarks/bench_figures.py --results /path/to/results/lajqi2012 --repeat 5
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import runpy
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


# --- the worker: one job in this interpreter ------------------------------------------------------


class _Named(dict):
    """What Snakemake hands a script as ``snakemake.input`` etc.: a mapping read by attribute."""

    def __getattr__(self, name):
        try:
            return self[name]
        except KeyError:
            raise AttributeError(name) from None


def _snakemake(job, tire, results: Path, config: dict, vehicle: str, out: Path, log: Path):
    """The ``snakemake`` object of the job's script: the inputs, outputs and params its rule in
    workflow/rules/report.smk passes, on the study's tables in ``results``."""
    dpi, study, n_base = config["figures"]["dpi"], config["study"], config["sobol"]["n_base"]
    sobol = results / "sobol"
    if job == "sobol_figures":
        inputs = dict(
            indices=sobol / "indices.parquet",
            s2=sobol / "indices_s2.parquet",
            convergence=sobol / "convergence.parquet",
            sobol_metrics=sobol / "metrics.parquet",
            metrics=results / "metrics.parquet",
        )
        outputs = {
            key: out / f"{key}_{tire}.png" for key in ("convergence", "indices", "s2", "distributions")
        }
        params = dict(
            dpi=dpi,
            title=f"{study}: Sobol indices, N = {n_base}",
            distributions_title=f"{study}: output distributions",
            n_base=n_base,
            metrics=config["sobol"]["metrics"],
        )
    elif job == "sobol_time_figures":
        part = results / "parts" / "sobol" / "series_indices" / f"tire={tire}"
        inputs = dict(time=part / "indices_time.parquet", variance=part / "variance_time.parquet")
        outputs = dict(figure=out / f"sobol_time_{tire}.png")
        title = f"{study}: first-order Sobol indices over time, N = {n_base}"
        params = dict(dpi=dpi, road=config["road"], title=title)
    else:
        speeds = sorted(results.glob("speeds/v*.parquet"), key=lambda path: float(path.stem[1:]))
        inputs = dict(verification=results / "verification" / "sine.parquet", speeds=speeds)
        inputs["oat"] = results / "oat" / "oat.parquet"
        keys = (
            "fig05",
            "fig06",
            "fig08",
            "fig09",
            "fig10",
            "fig11",
            "tire_models",
            "fig12",
            "fig13",
            "fig14",
        )
        outputs = {key: out / f"{key}.png" for key in keys}
        oat_speeds = (
            config["oat"]["speed_kmh"]
            if isinstance(config["oat"]["speed_kmh"], list)
            else [config["oat"]["speed_kmh"]]
        )
        outputs["oat_more"] = [
            out / f"{key}_v{v:g}.png" for v in oat_speeds[1:] for key in ("fig12", "fig13", "fig14")
        ]
        params = dict(
            dpi=dpi,
            amplitude=config["verification"]["amplitude"],
            omega=config["verification"]["omega"],
            vehicle=vehicle,
            speeds=[path.stem[1:] for path in speeds],
            oat_speeds=[float(v) for v in oat_speeds],
        )

    def strings(mapping):  # paths as Snakemake passes them
        return _Named({k: [str(p) for p in v] if isinstance(v, list) else str(v) for k, v in mapping.items()})

    return _Named(
        input=strings(inputs),
        output=strings(outputs),
        params=_Named(params),
        wildcards=_Named(tire=tire),
        log=[str(log)],
        config=config,
    )


def worker(args):
    import yaml

    config = yaml.safe_load(Path(args.config).read_text())
    vehicle = str(Path(args.config).resolve().parents[1] / config["vehicle"])  # relative to the project
    if not Path(vehicle).exists():
        vehicle = config["vehicle"]
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    snakemake = _snakemake(args.job, args.tire, Path(args.results), config, vehicle, out, out / "job.log")
    script = str(Path(os.environ["PYTHONPATH"]) / "workflow" / "scripts" / f"{args.job}.py")
    stderr = sys.stderr

    def run():  # the job's script, as Snakemake runs it (which sends stderr to the job's log)
        runpy.run_path(script, init_globals=dict(snakemake=snakemake), run_name="__main__")
        sys.stderr.close()
        sys.stderr = stderr

    run()  # cold: the parent times this interpreter from start to end

    from qvm.plots import layout

    figures: dict[str, list] = {}
    mark = [0.0]
    save = layout.save

    def timed_save(fig, path, dpi):
        start = time.process_time()
        saved = save(fig, path, dpi)
        end = time.process_time()
        figures.setdefault(Path(path).stem, []).append((start - mark[0], end - start))
        mark[0] = time.process_time()
        return saved

    layout.save = timed_save
    warm_start = time.process_time()
    work = []
    for _ in range(args.repeat):
        mark[0] = start = time.process_time()
        run()
        work.append(time.process_time() - start)
    layout.save = save
    rows = {
        name: dict(
            build=min(b for b, _ in times),
            save=min(s for _, s in times),
            kb=(out / f"{name}.png").stat().st_size / 1024,
        )
        for name, times in figures.items()
    }
    print(json.dumps(dict(work=min(work), total_warm=time.process_time() - warm_start, figures=rows)))


# --- the parent: every job in a fresh interpreter, on this tree and on a baseline -----------------

JOBS = [("sobol_figures", "linear"), ("sobol_figures", "liftoff")]
JOBS += [("sobol_time_figures", "linear"), ("sobol_time_figures", "liftoff"), ("paper_figures", "")]


def _worker_run(tree: Path, job, tire, args, out: Path) -> dict:
    """One fresh interpreter running ``job`` on the code of ``tree``: its times."""
    command = [sys.executable, __file__, "--worker", "--job", job, "--tire", tire]
    command += ["--results", args.results, "--config", args.config, "--out", str(out / f"{job}_{tire}")]
    command += ["--repeat", str(args.repeat)]
    env = dict(os.environ, PYTHONPATH=str(tree))
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    done = subprocess.run(command, env=env, capture_output=True, text=True, cwd=tempfile.gettempdir())
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode:
        sys.exit(f"{job} {tire} failed on {tree}:\n{done.stderr}")
    result = json.loads(done.stdout.strip().splitlines()[-1])
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    result["cold"] = cpu - result["total_warm"]  # start-up and the first run only
    return result


def measure(trees: dict, args, out: Path) -> dict:
    """Every job on every tree, ``--runs`` times, the trees taking turns (a load that changes
    during the benchmark then weighs on both): the least of each time."""
    runs = {name: {} for name in trees}
    for _ in range(args.runs):
        for job, tire in JOBS:
            for name, tree in trees.items():
                result = _worker_run(tree, job, tire, args, out / name.replace(" ", "_"))
                runs[name].setdefault(f"{job} {tire}".strip(), []).append(result)
    found = {}
    for name, jobs in runs.items():
        found[name] = {}
        for key, results in jobs.items():
            best = dict(cold=min(r["cold"] for r in results), work=min(r["work"] for r in results))
            best["figures"] = {
                figure: {
                    field: min(r["figures"][figure][field] for r in results)
                    for field in ("build", "save", "kb")
                }
                for figure in results[0]["figures"]
            }
            found[name][key] = best
    return found


def _export(rev: str, dest: Path) -> Path:
    dest.mkdir(parents=True)
    archive = subprocess.run(
        ["git", "-C", str(ROOT), "archive", rev, "qvm", "workflow/scripts"], capture_output=True, check=True
    )
    subprocess.run(["tar", "-x", "-C", str(dest)], input=archive.stdout, check=True)
    return dest


def report(runs: dict):
    names = list(runs)
    first = runs[names[0]]
    print("\nper job [s]: cold (fresh interpreter: start-up and one run), work (a run after it), start-up")
    header = f"{'job':28s}" + "".join(
        f" {n + ' ' + k:>18s}" for n in names for k in ("cold", "work", "start")
    )
    print(header + ("   ratio cold   work" if len(names) > 1 else ""))
    totals = {n: [0.0, 0.0] for n in names}
    for job in first:
        line = f"{job:28s}"
        for n in names:
            r = runs[n][job]
            totals[n][0] += r["cold"]
            totals[n][1] += r["work"]
            line += f" {r['cold']:18.2f} {r['work']:18.2f} {r['cold'] - r['work']:18.2f}"
        if len(names) > 1:
            a, b = runs[names[1]][job], runs[names[0]][job]
            line += f"   {a['cold'] / b['cold']:10.1f} {a['work'] / b['work']:6.1f}"
        print(line)
    line = f"{'all five jobs':28s}"
    for n in names:
        cold, work = totals[n]
        line += f" {cold:18.2f} {work:18.2f} {cold - work:18.2f}"
    if len(names) > 1:
        (c0, w0), (c1, w1) = totals[names[0]], totals[names[1]]
        line += f"   {c1 / c0:10.1f} {w1 / w0:6.1f}"
    print(line)
    print("\nper figure [s] (least of the repeats): build, save (draw + PNG), PNG size [kB]")
    header = f"{'figure':28s}" + "".join(
        f" {n + ' ' + k:>16s}" for n in names for k in ("build", "save", "kB")
    )
    print(header + ("   ratio build+save" if len(names) > 1 else ""))
    for job in first:
        for figure in first[job]["figures"]:
            line = f"{figure:28s}"
            for n in names:
                f = runs[n][job]["figures"].get(figure)
                line += f" {f['build']:16.3f} {f['save']:16.3f} {f['kb']:16.0f}" if f else " " * 51
            if len(names) > 1 and figure in runs[names[1]][job]["figures"]:
                a, b = runs[names[1]][job]["figures"][figure], first[job]["figures"][figure]
                line += f"   {(a['build'] + a['save']) / (b['build'] + b['save']):10.1f}"
            print(line)


def main():
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--results", default=str(ROOT / "results" / "lajqi2012"), help="a finished study")
    parser.add_argument("--config", default=str(ROOT / "config" / "config.yaml"), help="its config")
    parser.add_argument("--baseline", help="git revision to compare with")
    parser.add_argument("--repeat", type=int, default=3, help="warm runs per interpreter")
    parser.add_argument("--runs", type=int, default=3, help="fresh interpreters per job")
    parser.add_argument("--out", help="where the figures go (default: a temporary directory)")
    parser.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    parser.add_argument("--job", help=argparse.SUPPRESS)
    parser.add_argument("--tire", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.worker:
        return worker(args)
    args.results, args.config = str(Path(args.results).resolve()), str(Path(args.config).resolve())
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(args.out or tmp)
        print(f"{os.cpu_count()} cores, load average {os.getloadavg()[0]:.2f}; results: {args.results}")
        trees = {"this tree": ROOT}
        if args.baseline:
            trees[args.baseline] = _export(args.baseline, Path(tmp) / "baseline")
        report(measure(trees, args, out))
        print(f"\nload average after: {os.getloadavg()[0]:.2f} (timings on a shared machine vary)")


if __name__ == "__main__":
    main()
