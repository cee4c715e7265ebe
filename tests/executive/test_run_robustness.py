"""`dishwasher run` under a hostile environment: signals, odd command-line values, an --out that holds a run.

SIGTERM and SIGHUP halt the tree as Ctrl-C does and still write a partial result (exit 128 + the signal);
command-line values are checked before anything is built or written; an --out holding an earlier run gets
that run moved into previous_run/; two runs of one seed write the same bytes, whatever the hash seed.
"""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest
from exec_fakes import FakeWorld

from executive.cli import main
from executive.cli.run import TrialInputError, exit_code_for, run_trial
from executive.outdir import PREVIOUS

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent

# The real command line, with the fake world in place of pybullet's (the only change to the product).
CLI_WITH_FAKE_WORLD = """
import sys
sys.path.insert(0, {here!r})
from exec_fakes import FakeWorld
import executive.cli.run as run
run._build_world = lambda factory, **kw: FakeWorld(**kw)
from executive.cli import main
sys.exit(main(sys.argv[1:]))
"""


def run_cli(args: list[str], env: dict | None = None, **popen) -> subprocess.Popen:
    script = CLI_WITH_FAKE_WORLD.format(here=str(HERE))
    return subprocess.Popen(
        [sys.executable, "-c", script, *args],
        cwd=ROOT,
        env={**os.environ, **(env or {})},
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        **popen,
    )


LONG_TREE = """
imports: [exec_fakes]
root:
  sequence:
    name: Long
    children:
      - t_snap: {}
      - t_move: {name: drive, duration: 60}
"""


@pytest.mark.parametrize("sig, code", [(signal.SIGTERM, 143), (signal.SIGHUP, 129), (signal.SIGINT, 130)])
def test_a_signal_halts_the_tree_and_leaves_a_partial_result(write, tmp_path, sig, code):
    tree = write("long.yaml", LONG_TREE)
    out = tmp_path / "run"
    proc = run_cli(["run", str(tree), "--out", str(out), "--gui"])  # --gui: real time, so it runs for 60 s
    trace = out / "trace.jsonl"
    deadline = time.monotonic() + 30
    while not list(out.glob("artifacts/*.jpg")) and time.monotonic() < deadline:
        time.sleep(0.05)  # until the first tick (t_snap saves a frame)
    time.sleep(0.3)  # the drive is running
    started = time.monotonic()
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=60)
    assert time.monotonic() - started < 15  # halted, not run to its end
    name = signal.Signals(sig).name
    assert proc.returncode == code, err
    result = json.loads((out / "result.json").read_text())
    assert result["status"] == "interrupted" and result["signal"] == name and name in result["reason"]
    assert exit_code_for(result) == code
    notes = [json.loads(line).get("note", "") for line in trace.read_text().splitlines()]
    assert f"halted: interrupted by {name}" in notes  # the running drive was halted
    assert (out / "report.html").is_file() and "drive" in (out / "tree.txt").read_text()


@pytest.mark.parametrize(
    "args, says",
    [
        (["--seed", "-1"], "--seed -1"),
        (["--seed", str(2**64)], "--seed"),
        (["--out", "@file"], "a file is there"),
        (["--out", "@file/below"], "is a file"),
        (["--out", "@readonly/run"], "not writable"),
        (["--out", "@foreign"], "other files than a run's"),
    ],
)
def test_command_line_values_are_checked_before_anything_is_written(write, tmp_path, capsys, args, says):
    tree = write("t.yaml", "root: {always_success: {}}\n")
    (tmp_path / "file").write_text("not a folder\n")
    (tmp_path / "foreign").mkdir()
    (tmp_path / "foreign" / "notes.txt").write_text("mine\n")
    readonly = tmp_path / "readonly"
    readonly.mkdir()
    readonly.chmod(0o500)
    if os.geteuid() == 0:  # root writes anywhere it may; the kernel still refuses a process's /proc folder
        readonly = Path("/proc/1")
    args = [a.replace("@readonly", str(readonly)).replace("@", f"{tmp_path}/") for a in args]
    if "--out" not in args:
        args += ["--out", str(tmp_path / "run")]
    before = sorted(p.name for p in tmp_path.iterdir())
    assert main(["run", str(tree), *args]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and says in err, err
    assert sorted(p.name for p in tmp_path.iterdir()) == before  # nothing written
    assert sorted(p.name for p in (tmp_path / "foreign").iterdir()) == ["notes.txt"]


def test_a_bad_tree_leaves_no_output_folder(write, tmp_path, capsys):
    tree = write("bad.yaml", "root: {no_such_skill_at_all: {}}\n")
    assert main(["run", str(tree), "--out", str(tmp_path / "run")]) == 2
    assert not (tmp_path / "run").exists()
    assert "bad.yaml:1:8" in capsys.readouterr().err


SNAP_TREE = "imports: [exec_fakes]\nroot:\n  sequence:\n    children:\n      - t_snap: {}\n      - t_snap: {}\n"
QUIET_TREE = "imports: [exec_fakes]\nroot: {t_write: {value: 2}}\n"


def trial(tree, out, **kw):
    return run_trial(tree, "hsr", None, 5, out, world_factory=FakeWorld, load_project_skills=False, **kw)


def test_an_earlier_run_is_moved_aside_never_mixed(write, tmp_path):
    out = tmp_path / "run"
    first = trial(write("snap.yaml", SNAP_TREE), out, video=True)
    assert len(list((out / "artifacts").glob("*.jpg"))) == 2 and "video" in first["files"]
    (out / "trial.log").write_text("the evaluator's capture of this trial\n")
    second = trial(write("quiet.yaml", QUIET_TREE), out)
    assert "video" not in second["files"] and not any(out.glob("video.*"))
    assert not list((out / "artifacts").glob("*.jpg"))  # no frame of the first run beside the second
    assert "0000_camera.jpg" not in (out / "report.html").read_text()
    previous = out / PREVIOUS
    assert json.loads((previous / "result.json").read_text())["tree"].endswith("snap.yaml")
    assert len(list((previous / "artifacts").glob("*.jpg"))) == 2 and any(previous.glob("video.*"))
    assert (out / "trial.log").is_file() and not (previous / "trial.log").exists()
    trial(write("quiet.yaml", QUIET_TREE), out)  # one earlier run is kept: the one before it goes
    assert json.loads((previous / "result.json").read_text())["tree"].endswith("quiet.yaml")
    assert not (previous / PREVIOUS).exists()
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "thesis.tex").write_text("\\section{}\n")
    with pytest.raises(TrialInputError, match="other files"):
        trial(write("quiet.yaml", QUIET_TREE), tmp_path / "mine")


MANY_PARAMS = textwrap.dedent('''
    from py_trees.common import Status
    from executive.registry import skill
    from executive.skill import Skill, SkillParams

    @skill("t_many_params")
    class ManyParams(Skill):
        """A skill with many parameters, all set by the tree."""

        class Params(SkillParams):
            alpha: int = 0
            bravo: int = 0
            charlie: int = 0
            delta: int = 0
            echo: int = 0
            foxtrot: int = 0
            golf: int = 0
            hotel: int = 0

        def update(self):
            self.feedback_message = "done"
            return Status.SUCCESS
''')

DETERMINISM_SCRIPT = """
import sys
sys.path.insert(0, {here!r})
from exec_fakes import FakeWorld
from executive.cli.run import run_trial
run_trial(sys.argv[1], "hsr", None, 11, sys.argv[2], world_factory=FakeWorld, load_project_skills=False,
          video=True)
"""


def test_two_runs_of_one_seed_write_the_same_bytes_but_wall_times(tmp_path):
    (tmp_path / "team_many_params.py").write_text(MANY_PARAMS)
    params = ", ".join(f"{k}: {i}" for i, k in enumerate(["hotel", "alpha", "golf", "bravo", "foxtrot", "charlie"]))
    tree = tmp_path / "t.yaml"
    tree.write_text(
        "imports: [exec_fakes, team_many_params]\nroot:\n  sequence:\n    children:\n"
        f"      - t_many_params: {{{params}, delta: 9, echo: 8}}\n      - t_snap: {{}}\n"
        "      - t_move: {duration: 0.5}\n      - t_detect: {}\n"
    )
    outs = []
    for hash_seed in ("1", "2", "3"):
        out = tmp_path / f"run{hash_seed}"
        script = DETERMINISM_SCRIPT.format(here=str(HERE))
        env = {**os.environ, "PYTHONHASHSEED": hash_seed}
        subprocess.run([sys.executable, "-c", script, str(tree), str(out)], cwd=ROOT, env=env, check=True)
        outs.append(out)
    files = sorted(str(p.relative_to(outs[0])) for p in outs[0].rglob("*") if p.is_file())
    assert {"result.json", "trace.jsonl", "tree.txt", "report.html", "timeline.png"} <= set(files)
    wall = re.compile(rb'("wall_time_s": )[0-9.]+|(<th>wall time</th><td>)[0-9.]+ s')
    for other in outs[1:]:
        assert sorted(str(p.relative_to(other)) for p in other.rglob("*") if p.is_file()) == files
        for name in files:
            a, b = ((o / name).read_bytes() for o in (outs[0], other))
            assert wall.sub(rb"\1\2", a) == wall.sub(rb"\1\2", b), name
    text = (outs[0] / "tree.txt").read_text()
    assert "alpha=1, bravo=3, charlie=5, delta=9, echo=8, foxtrot=4, golf=2, hotel=0" in text


@pytest.mark.parametrize("command", [["scene"], ["validate", "--kind", "scenario", "world/scenarios/hard.yaml"]])
def test_every_command_refuses_a_negative_seed_in_one_line(tmp_path, capsys, command):
    assert main([*command, "--seed", "-1", *(["--out", str(tmp_path / "x")] if command == ["scene"] else [])]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "--seed -1" in err and not (tmp_path / "x").exists()
