"""Each command imports what it uses (issue 16): the start-up is most of a short command's time."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

HEAVY = ("matplotlib", "gunbu.music.audio", "librosa", "soundfile", "lameenc", "ray", "jsonschema")


def _modules_after(code: str, cwd: Path) -> set[str]:
    probe = f"{code}\nimport sys, json\nprint(json.dumps(sorted(sys.modules)))"
    res = subprocess.run([sys.executable, "-c", probe], cwd=cwd, capture_output=True, text=True, check=True)
    return set(json.loads(res.stdout.strip().splitlines()[-1]))


def test_a_midi_show_without_sound_loads_no_plotting_audio_or_batch_library(tmp_path: Path) -> None:
    code = (
        "from pathlib import Path\n"
        "from gunbu.demo import write_demo_song\n"
        "from gunbu.pipeline import ShowOptions, generate\n"
        "song = write_demo_song('paper1', Path('p1.mid'))\n"
        "generate(song, Path('show'), ShowOptions(dancers=3, no_audio=True))\n"
    )
    loaded = _modules_after(code, tmp_path)
    assert (tmp_path / "show" / "formations.png").is_file()  # drawn, in the second process
    assert not {m for m in loaded if m.split(".")[0] in HEAVY or m in HEAVY}


def test_help_and_the_parser_load_no_stage(tmp_path: Path) -> None:
    loaded = _modules_after("from gunbu.cli import build_parser\nbuild_parser()", tmp_path)
    assert not {m for m in loaded if m.startswith(("numpy", "scipy", "gunbu.music", "gunbu.choreo", "ray"))}
    assert not {"gunbu.batch", "gunbu.about"} & loaded  # batch's and --version's, when they run


def test_reading_a_plan_loads_no_scipy_and_no_version_lookup(tmp_path: Path) -> None:
    """The formation sheet's second process unpickles the plan: the classes, not the planner's scipy."""
    code = (
        "import pickle\n"
        "from gunbu.choreo import plan\n"
        "from gunbu.demo import write_demo_song\n"
        "from gunbu.motion import Library\n"
        "from gunbu.music import analyze\n"
        "from gunbu.stage import Stage\n"
        "from pathlib import Path\n"
        "song = write_demo_song('paper1', Path('p1.mid'))\n"
        "p = plan(analyze(song), 3, Library.vocabulary(), Stage(), 0)\n"
        "Path('plan.pickle').write_bytes(pickle.dumps(p))\n"
    )
    subprocess.run([sys.executable, "-c", code], cwd=tmp_path, check=True, capture_output=True)
    loaded = _modules_after("import pickle\npickle.loads(open('plan.pickle', 'rb').read())", tmp_path)
    assert "gunbu.choreo.model" in loaded
    assert not {m for m in loaded if m.startswith(("scipy", "importlib.metadata", "gunbu.choreo.planner"))}
