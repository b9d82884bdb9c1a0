"""``make bench``: run every area's benchmark and rewrite docs/BENCHMARKS.md from their outputs.

Convention (also stated at the top of docs/BENCHMARKS.md): each ``bench/bench_<area>.py`` prints one
Markdown section to stdout starting with ``## <Area>`` and exits 0; progress goes to stderr. This
collector runs the scripts that exist, in a fixed order, under one time budget (the issue asks for
``make bench`` within 15 minutes on the 2-core machine), and regenerates the file. The long runs
(``LONG``: the 10,000-input fuzz, the 20-minute song, the 20-song Ray batch) do not fit in that budget: ``make bench-long``
runs them without a budget, and every run keeps the sections of the areas it did not run, each
marked with the date it was measured.

    .venv/bin/python bench/run_all.py                 # every area but the long runs
    .venv/bin/python bench/run_all.py --long          # the long runs only, without a time budget
    .venv/bin/python bench/run_all.py --only quality  # one area (the others' sections are kept)
    .venv/bin/python bench/run_all.py --dry-run       # print the file instead of writing it
"""

from __future__ import annotations

import argparse
import datetime as dt
import os
import platform
import re
import subprocess
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
BENCH = REPO / "bench"
OUT = REPO / "docs" / "BENCHMARKS.md"
AREAS = ("music", "motion", "retarget", "stage", "choreo", "lighting", "show", "studio", "fuzz", "quality")
LONG = ("fuzz", "long", "batch")  # run by make bench-long (run_all.py --long), without a time budget
TOTAL_BUDGET_S = 14 * 60  # leaves a minute of the 15 for setup and writing
# Each script's share of the time that is left when it starts, by weight (seconds it is planned to
# take under make bench): a script that finishes early hands its slack to the later ones, and quality,
# run last, gets whatever remains. Scripts that honour GUNBU_BENCH_BUDGET_S stop starting work when
# their share is used up; the others are given arguments (ARGS) that keep them within it.
WEIGHT = {  # about each script's seconds on the idle 2-core machine with ARGS (2026-12-17 runs)
    "music": 95,
    "motion": 8,
    "retarget": 30,
    "stage": 20,
    "choreo": 60,
    "lighting": 25,
    "show": 20,
    "studio": 45,
    "fuzz": 40,
    "audio": 60,
    "batch": 60,
    "exports": 45,
    "library": 15,
    "long": 60,
    "realism": 40,
    "render": 55,
    "sheets": 35,
    "speed": 60,
    "staging": 70,
    "viewer": 20,
    "quality": 80,
}
DEFAULT_WEIGHT = 30
ARGS: dict[str, tuple[str, ...]] = {
    "audio": ("--songs", "2"),
    "realism": ("--songs", "2"),
    "render": ("--seconds", "4"),
    "speed": ("--runs", "3"),
    "viewer": ("--frames", "150"),
}
MIN_SCRIPT_S = 10.0


def share_of(area: str, left_s: float, remaining: list[str]) -> float:
    """The seconds ``area`` may take out of ``left_s``, shared by weight with the ``remaining`` areas
    (``area`` first); the last area gets everything left."""
    if remaining[-1] == area:
        return left_s
    weights = [WEIGHT.get(a, DEFAULT_WEIGHT) for a in remaining]
    return min(left_s, max(MIN_SCRIPT_S, left_s * weights[0] / sum(weights)))


HEADER = """# Benchmarks

This file is **generated** by `make bench` (which runs `.venv/bin/python bench/run_all.py`). Do not
edit the sections by hand: the collector rewrites the whole file from the outputs of the bench scripts.

## How the file is produced (the convention every bench script follows)
- One script per area: `bench/bench_<area>.py` (music, motion, retarget, stage, choreo, lighting,
  show, quality; any other `bench_*.py` is run too, before quality), runnable alone with `.venv/bin/python bench/bench_<area>.py`.
- The script prints **one Markdown section to stdout**, starting with the line `## <Area>` (e.g.
  `## Stage`), containing its tables, the numbers against the issue's targets, and the command that
  reproduces them. Progress and diagnostics go to stderr, never stdout.
- The script exits 0 (a failed target is reported in the section, not by the exit status).
- `bench/run_all.py` runs every script that exists (missing ones are listed as skipped), collects the
  sections in the order above, and rewrites this file with the header, the machine (cores, CPU model,
  memory) and the date. `make bench` must finish within 15 minutes on the 2-core machine for all
  scripts: each gets a share of the time left when it starts, by a weight in `bench/run_all.py`
  (slack from a fast script flows to the later ones), and runs with the arguments listed there (e.g.
  fewer songs). The collector passes the script's share in seconds in the environment variable
  `GUNBU_BENCH_BUDGET_S` (scripts with sweeps stop starting work when it is used up) and stops a
  script that overruns it.
"""


def cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def memory_gib() -> str:
    try:
        for line in Path("/proc/meminfo").read_text().splitlines():
            if line.startswith("MemTotal:"):
                return f"{int(line.split()[1]) / 1024 / 1024:.1f} GiB"
    except OSError:
        pass
    return "unknown"


def machine_lines() -> list[str]:
    return [
        f"- cores (`nproc`): {os.cpu_count()}",
        f"- CPU: {cpu_model()}",
        f"- memory: {memory_gib()}",
        f"- Python {platform.python_version()}, {platform.system()} {platform.release()}",
    ]


def _section_of(stdout: str) -> str | None:
    """The Markdown from the first ``## `` heading on, or None when the script printed none."""
    lines = stdout.splitlines()
    for i, line in enumerate(lines):
        if line.startswith("## "):
            return "\n".join(lines[i:]).rstrip() + "\n"
    return None


def run_script(area: str, budget_s: float | None, bench_dir: Path = BENCH) -> tuple[str, float, str]:
    """Run ``bench_<area>.py`` (``budget_s`` None: without a limit); return (section, seconds, status)."""
    script = bench_dir / f"bench_{area}.py"
    title = area.capitalize()
    env = dict(os.environ)
    env["PYTHONPATH"] = str(REPO / "src") + os.pathsep + env.get("PYTHONPATH", "")
    env["GUNBU_BENCH_BUDGET_S"] = str(int(budget_s)) if budget_s else "0"  # 0: no budget
    t0 = time.perf_counter()
    try:
        proc = subprocess.run(
            [sys.executable, str(script), *ARGS.get(area, ())],
            cwd=REPO,
            env=env,
            capture_output=True,
            text=True,
            timeout=budget_s,
        )
    except subprocess.TimeoutExpired as exc:
        seconds = time.perf_counter() - t0
        partial = exc.stdout.decode() if isinstance(exc.stdout, bytes) else (exc.stdout or "")
        section = _section_of(partial)
        note = (
            f"_Stopped by the collector after {seconds:.0f} s (budget {budget_s or 0:.0f} s); run "
            f"`.venv/bin/python bench/bench_{area}.py` alone for its full output._\n"
        )
        return ((section + "\n" + note) if section else f"## {title}\n\n{note}"), seconds, "timeout"
    seconds = time.perf_counter() - t0
    sys.stderr.write(proc.stderr[-4000:])
    section = _section_of(proc.stdout)
    if proc.returncode != 0 or section is None:
        tail = "\n".join(proc.stderr.strip().splitlines()[-8:])
        why = f"exit status {proc.returncode}" if proc.returncode != 0 else "no '## ' section on stdout"
        body = f"## {title}\n\n_The benchmark script failed ({why}) after {seconds:.0f} s:_\n\n```\n{tail}\n```\n"
        return body, seconds, "failed"
    return section, seconds, "ok"


MARK = re.compile(r"^<!-- bench:(?P<area>[\w-]+) (?P<meta>.*) -->$", re.M)


def marked(area: str, section: str, when: str, cmd: str, seconds: float, status: str) -> str:
    """A section with the marker line that lets a later run keep it: area, date, command, status."""
    meta = f"date={when}; seconds={seconds:.0f}; status={status}; cmd={cmd}"
    return f"<!-- bench:{area} {meta} -->\n{section.rstrip()}\n"


def kept_sections(text: str) -> dict[str, tuple[dict[str, str], str]]:
    """The marked sections of an earlier file: area → (its marker's fields, the section with marker)."""
    found = list(MARK.finditer(text))
    out: dict[str, tuple[dict[str, str], str]] = {}
    for i, m in enumerate(found):
        end = found[i + 1].start() if i + 1 < len(found) else len(text)
        meta = dict(kv.split("=", 1) for kv in m["meta"].split("; ") if "=" in kv)
        out[m["area"]] = (meta, text[m.start() : end].rstrip() + "\n")
    return out


def build_file(
    sections: list[str],
    summary: list[tuple[str, str, float, str]],
    started: dt.datetime,
    total_s: float,
    budget_s: float = TOTAL_BUDGET_S,
) -> str:
    parts = [HEADER, "## Last run", ""]
    parts.append(
        f"- date: {started.strftime('%Y-%m-%d %H:%M UTC')}; total {total_s / 60:.1f} min "
        f"(budget {budget_s / 60 + 1:.0f} min for `make bench`; `make bench-long` runs "
        f"{', '.join(LONG)} without one)"
    )
    parts += machine_lines()
    parts += ["", "| area | command | status | time (s) |", "|---|---|---|---:|"]
    for area, cmd, seconds, status in summary:
        parts.append(f"| {area} | `{cmd}` | {status} | {seconds:.0f} |")
    parts.append("")
    return "\n".join(parts) + "\n" + "\n".join(s.rstrip() + "\n" for s in sections)


def all_areas(bench_dir: Path = BENCH) -> tuple[str, ...]:
    """The known areas in order, with any other ``bench_<area>.py`` found (sorted) before quality."""
    found = sorted(p.stem[len("bench_") :] for p in bench_dir.glob("bench_*.py"))
    extra = [a for a in found if a not in AREAS]
    return (*AREAS[:-1], *extra, AREAS[-1])


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--only", help="comma-separated areas to run (default: all that exist)")
    ap.add_argument("--long", action="store_true", help=f"run the long areas ({', '.join(LONG)}) only")
    ap.add_argument("--dry-run", action="store_true", help="print the file instead of writing it")
    ap.add_argument("--budget-s", type=float, default=TOTAL_BUDGET_S, help=argparse.SUPPRESS)
    ap.add_argument("--bench-dir", type=Path, default=BENCH, help=argparse.SUPPRESS)
    ap.add_argument("--out", type=Path, default=OUT, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    bench_dir, total = args.bench_dir, args.budget_s
    areas = all_areas(bench_dir)
    if args.only:
        wanted = tuple(a.strip() for a in args.only.split(",") if a.strip())
    else:
        wanted = tuple(a for a in areas if (a in LONG) == args.long)
    unknown = [a for a in wanted if a not in areas]
    if unknown:
        sys.stderr.write(f"run_all: unknown area(s) {', '.join(unknown)}; choose from {', '.join(areas)}\n")
        return 2
    kept = kept_sections(args.out.read_text(encoding="utf-8")) if args.out.is_file() else {}
    started = dt.datetime.now(dt.UTC)
    when = started.strftime("%Y-%m-%d %H:%M UTC")
    t0 = time.perf_counter()
    present = [a for a in wanted if (bench_dir / f"bench_{a}.py").is_file()]
    fresh: dict[str, str] = {}
    summary: list[tuple[str, str, float, str]] = []
    for area in areas:
        cmd = " ".join((f".venv/bin/python bench/bench_{area}.py", *ARGS.get(area, ())))
        if area not in wanted:
            meta = kept.get(area, ({}, ""))[0]
            status = f"kept from {meta['date']}" if "date" in meta else "not run yet"
            summary.append((area, meta.get("cmd", cmd), float(meta.get("seconds", 0)), status))
            continue
        if area not in present:
            summary.append((area, cmd, 0.0, "skipped (no script yet)"))
            continue
        budget: float | None = None
        if area not in LONG or args.only:
            budget = share_of(area, total - (time.perf_counter() - t0), present[present.index(area) :])
            if budget < 5:
                summary.append((area, cmd, 0.0, "skipped (time budget used up)"))
                continue
        sys.stderr.write(f"run_all: {cmd} (budget {f'{budget:.0f} s' if budget else 'none'})\n")
        section, seconds, status = run_script(area, budget, bench_dir)
        fresh[area] = marked(area, section, when, cmd, seconds, status)
        summary.append((area, cmd, seconds, status))
    sections = [fresh.get(a) or kept.get(a, ({}, ""))[1] for a in areas]
    text = build_file([s for s in sections if s], summary, started, time.perf_counter() - t0, total)
    if args.dry_run:
        sys.stdout.write(text)
    else:
        args.out.write_text(text, encoding="utf-8")
        sys.stderr.write(f"run_all: wrote {args.out}\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
