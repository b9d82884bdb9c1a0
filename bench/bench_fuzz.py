"""Fuzzing Gunbu's readers (issue 17): at least 10,000 damaged MIDI, BVH and audio files.

Each input is a seed file of :mod:`fuzz_corpus` with a few random edits (bytes flipped, overwritten
with values such as ``1e9``, ``nan`` or ``0xFFFFFFFF``, inserted, deleted, cut, repeated; BVH also
token by token), read in this process by the reader the command line uses (``analyze`` for MIDI,
``read_bvh`` + forward kinematics for BVH, the recording checks + ``load_recording`` for audio).
The corpus of the cases the adversarial run found is also run through the command line itself, in
child processes, to count exit statuses and stderr lines.

Counts: inputs tried, clean errors (one ``gunbu: error:`` line), successes, tracebacks (any other
exception) and internal errors (exit status 1) — the last two must be 0 — and the worst time and
the peak memory. Seeded: the same inputs every run.

    .venv/bin/python bench/bench_fuzz.py [--inputs 10000] [--seed 0]
"""

from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import fuzz_corpus as fc  # noqa: E402

SHARE = {"midi": 0.4, "bvh": 0.4, "audio": 0.2}
BUDGET_S = float(os.environ.get("GUNBU_BENCH_BUDGET_S", "0") or 0)
CORPUS_RESERVE_S = 90.0
COMMANDS = {"midi": ["analyze"], "bvh": ["import-bvh", "--out"], "audio": ["analyze"]}


def fuzz_readers(
    n_inputs: int, seed: int, folder: Path, stop_at: float = float("inf")
) -> tuple[Counter[tuple[str, str]], list[fc.Outcome], dict[str, fc.Outcome]]:
    """Mutated inputs, the kinds interleaved by their shares, until ``n_inputs`` or ``stop_at``."""
    rng = np.random.default_rng(seed)
    seeds = fc.seeds()
    for kind in fc.KINDS:  # warm up: the readers' imports (librosa: seconds) are not an input's time
        fc.run_one(kind, seeds[kind][0], folder)
    counts: Counter[tuple[str, str]] = Counter()
    bad: list[fc.Outcome] = []
    worst: dict[str, fc.Outcome] = {}
    order = [k for k in fc.KINDS for _ in range(int(SHARE[k] * 10))]
    for i in range(n_inputs):
        if time.perf_counter() > stop_at:
            print(f"bench_fuzz: time budget reached after {i} inputs", file=sys.stderr)
            break
        kind = order[i % len(order)]
        base = seeds[kind][(i // len(order)) % len(seeds[kind])]
        data = fc.mutate_tokens(base, rng) if kind == "bvh" and i % 2 else fc.mutate(base, rng)
        out = fc.run_one(kind, data, folder)
        counts[(kind, out.result)] += 1
        if out.result in ("traceback", "multiline", "slow") and len(bad) < 20:
            bad.append(out)
        if kind not in worst or out.cpu_seconds > worst[kind].cpu_seconds:
            worst[kind] = out
        if (i + 1) % 1000 == 0:
            print(f"bench_fuzz: {i + 1}/{n_inputs}", file=sys.stderr)
    return counts, bad, worst


def run_corpus_cli(folder: Path) -> list[tuple[str, int, int, float, float]]:
    """(case, exit status, stderr lines, CPU seconds, peak GB) of each corpus case through the CLI."""
    rows = []
    for name, kind, data in fc.corpus():
        path = folder / f"case{fc.SUFFIX[kind]}"
        path.write_bytes(data)
        cmd = [sys.executable, "-m", "gunbu.cli", "-q", COMMANDS[kind][0], str(path)]
        if kind == "bvh":
            cmd += ["--out", str(folder / "lib")]
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        run = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        took = after.ru_utime + after.ru_stime - before.ru_utime - before.ru_stime
        peak = after.ru_maxrss / 2**20
        lines = len(run.stderr.splitlines())
        rows.append((name, run.returncode, lines, took, peak))
        print(
            f"bench_fuzz: {name}: exit {run.returncode}, {lines} stderr line(s), {took:.1f} s",
            file=sys.stderr,
        )
    return rows


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--inputs", type=int, default=10_000)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    t0 = time.perf_counter()
    # Under make bench the collector's budget (GUNBU_BENCH_BUDGET_S) stops the mutations early,
    # leaving time for the corpus through the command line; the table says how many were tried.
    stop_at = t0 + BUDGET_S - CORPUS_RESERVE_S if BUDGET_S > 0 else float("inf")
    with tempfile.TemporaryDirectory(prefix="gunbu-fuzz-") as tmp:
        counts, notable, slowest = fuzz_readers(args.inputs, args.seed, Path(tmp), stop_at)
        peak_gb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 2**20
        cli = run_corpus_cli(Path(tmp))
    total = time.perf_counter() - t0
    tried = sum(counts.values())

    def n(result: str, kind: str | None = None) -> int:
        return sum(v for (k, r), v in counts.items() if r == result and kind in (None, k))

    print("## Fuzz\n")
    print(
        f"{tried} damaged inputs read in one process (`.venv/bin/python bench/bench_fuzz.py "
        f"--inputs {args.inputs} --seed {args.seed}`, {total:.0f} s in all), then the {len(cli)} "
        "cases of issue 17's adversarial run through the command line.\n"
    )
    print("| reader | tried | clean errors | successes | tracebacks | over 30 s | worst CPU time (wall) |")
    print("|---|---|---|---|---|---|---|")
    worst = {k: o.cpu_seconds for k, o in slowest.items()}
    wall = {k: o.seconds for k, o in slowest.items()}
    for kind in fc.KINDS:
        k_tried = sum(v for (k, _), v in counts.items() if k == kind)
        print(
            f"| {kind} | {k_tried} | {n('clean', kind)} | {n('ok', kind)} | "
            f"{n('traceback', kind) + n('multiline', kind)} | {n('slow', kind)} | {worst.get(kind, 0):.2f} s ({wall.get(kind, 0):.2f} s) |"
        )
    print(
        f"| **all** | **{tried}** | {n('clean')} | {n('ok')} | **{n('traceback') + n('multiline')}** | "
        f"{n('slow')} | {max(worst.values(), default=0):.2f} s |\n"
    )
    print(
        f"Peak memory of the fuzzing process: {peak_gb:.2f} GB. Times are CPU seconds (the machine "
        "may be shared), wall clock in brackets.\n"
    )
    internal = sum(1 for _, code, *_ in cli if code == 1)
    one_line = sum(1 for _, code, lines, *_ in cli if code == 2 and lines == 1)
    refused = sum(1 for _, code, *_ in cli if code == 2)
    print(
        f"Command line on the corpus: {refused} refused ({one_line} with exactly one stderr line), "
        f"{sum(1 for _, c, *_ in cli if c == 0)} read, **{internal} internal errors**, worst "
        f"{max(r[3] for r in cli):.1f} s of CPU, peak {max(r[4] for r in cli):.2f} GB.\n"
    )
    print("| case | exit | stderr lines | CPU time |\n|---|---|---|---|")
    for name, code, lines, took, _ in cli:
        print(f"| {name} | {code} | {lines} | {took:.1f} s |")
    for o in notable:
        print(f"\n- {o.kind} {o.result}: `{o.detail}`")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
