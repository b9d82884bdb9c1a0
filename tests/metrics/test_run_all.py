"""The make-bench collector: runs each bench script, keeps its '## <Area>' section, reports failures."""

from __future__ import annotations

import importlib.util
import textwrap
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def run_all():
    spec = importlib.util.spec_from_file_location("run_all", REPO / "bench" / "run_all.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def script(folder: Path, area: str, body: str) -> None:
    (folder / f"bench_{area}.py").write_text(textwrap.dedent(body))


def test_sections_are_collected_in_order_and_failures_reported(run_all, tmp_path):
    script(
        tmp_path,
        "music",
        """
        import sys
        sys.stderr.write("working...\\n")
        print("noise before the section")
        print("## Music\\n\\n| n | s |\\n|---|---|\\n| 1 | 2 |")
    """,
    )
    script(tmp_path, "stage", "import sys\nsys.stderr.write('boom\\n')\nsys.exit(1)\n")
    script(tmp_path, "show", "print('no heading here')\n")
    script(tmp_path, "zeta", "print('## Zeta\\n\\nextra area')\n")
    out = tmp_path / "BENCHMARKS.md"
    assert run_all.main(["--bench-dir", str(tmp_path), "--out", str(out), "--budget-s", "60"]) == 0
    text = out.read_text()
    assert text.startswith("# Benchmarks")
    assert "noise before the section" not in text
    pos = [text.index(f"\n## {a}\n") for a in ("Music", "Stage", "Show", "Zeta")]
    assert pos == sorted(pos)
    assert "exit status 1" in text and "boom" in text
    assert "no '## ' section on stdout" in text
    assert "| retarget | `.venv/bin/python bench/bench_retarget.py` | skipped (no script yet) |" in text
    assert "cores (`nproc`)" in text and "CPU:" in text and "memory:" in text


def test_a_script_over_its_budget_is_stopped(run_all, tmp_path):
    script(tmp_path, "quality", "import time\nprint('## Quality\\n\\npartial', flush=True)\ntime.sleep(60)\n")
    out = tmp_path / "BENCHMARKS.md"
    assert (
        run_all.main(
            ["--bench-dir", str(tmp_path), "--out", str(out), "--budget-s", "6", "--only", "quality"]
        )
        == 0
    )
    text = out.read_text()
    assert "Stopped by the collector" in text
    assert "| quality |" in text and "timeout" in text


def test_each_script_gets_its_weighted_share_and_the_last_gets_the_rest(run_all):
    areas = ["music", "stage", "quality"]
    w = run_all.WEIGHT
    first = run_all.share_of("music", 600.0, areas)
    assert first == pytest.approx(600.0 * w["music"] / (w["music"] + w["stage"] + w["quality"]))
    # what music did not use is shared by the later ones: stage's share grows with the time left
    assert run_all.share_of("stage", 590.0, areas[1:]) > run_all.share_of("stage", 300.0, areas[1:])
    assert run_all.share_of("quality", 123.0, ["quality"]) == 123.0
    assert run_all.share_of("stage", 5.0, areas[1:]) == 5.0  # never more than is left


def test_a_partial_run_keeps_the_other_areas_sections_with_their_dates(run_all, tmp_path):
    script(tmp_path, "music", "print('## Music\\n\\nfirst music')\n")
    script(
        tmp_path, "fuzz", "import os\nprint('## Fuzz\\n\\nbudget=' + os.environ['GUNBU_BENCH_BUDGET_S'])\n"
    )
    out = tmp_path / "BENCHMARKS.md"
    common = ["--bench-dir", str(tmp_path), "--out", str(out), "--budget-s", "60"]
    assert run_all.main(common) == 0
    text = out.read_text()
    assert "first music" in text and "## Fuzz" not in text  # the long runs are not in make bench
    assert "| fuzz |" in text and "not run yet" in text
    assert run_all.main([*common, "--long"]) == 0
    text = out.read_text()
    assert "first music" in text and "budget=0" in text  # kept, and the long run had no budget
    assert "kept from " in text.split("| music |")[1].split("\n")[0]
    script(tmp_path, "music", "print('## Music\\n\\nsecond music')\n")
    assert run_all.main([*common, "--only", "music"]) == 0
    text = out.read_text()
    assert "second music" in text and "first music" not in text and "budget=0" in text
    assert text.index("## Music") < text.index("## Fuzz")
