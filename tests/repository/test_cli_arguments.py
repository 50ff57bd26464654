"""Every command refuses every bad argument up front: exit 2, one line on stderr, no traceback,
nothing written.  The bad values are generated from each command's own parser."""

import importlib
import math

import pytest

from rps_common import cli

COMMANDS = {
    "rps-experiment": "rps_experiments.experiment", "rps-sweep": "rps_experiments.sweep",
    "rps-calibrate": "rps_experiments.calibrate", "rps-train-elm": "rps_perception.train_elm",
    "rps-eval-gestures": "rps_perception.eval_gestures", "rps-collect-gestures": "rps_perception.collect_gestures",
    "rps-session-summary": "rps_session.summary", "rps-report": "rps_session.report",
    "rps-render-hands": "rps_tutor_sim.render_hands", "replay": "rps_session.replay",
    "rps-train-elm --front-end landmarks": "rps_perception.landmark_training",
}  # fmt: skip


class _Caught(Exception):
    def __init__(self, parser):
        self.parser = parser


def parser_of(module_name: str, monkeypatch) -> cli.Parser:
    """The parser a command's main() builds: caught as main() asks it to parse."""
    module = importlib.import_module(module_name)

    def catch(self, *args, **kwargs):
        if self.add_help:  # not train_elm's front-end pre-parser
            raise _Caught(self)
        return cli.argparse.ArgumentParser.parse_args(self, *args, **kwargs)

    monkeypatch.setattr(cli.Parser, "parse_args", catch)
    with pytest.raises(_Caught) as caught:
        module.main([])
    monkeypatch.undo()
    return caught.value.parser


def bad_values(action, tmp_path) -> list[str]:
    """Values the action's type must refuse."""
    kind = action.type
    if kind in (cli.out_dir, cli.out_file):
        blocker = tmp_path / "a_file"
        blocker.write_text("in the way")
        return [str(blocker / "out"), "/proc/rps-cannot-write/out"]
    if kind is cli.existing:
        return [str(tmp_path / "missing")]
    if not hasattr(kind, "lo"):
        return []
    values = ["abc", "nan", "inf", "-inf"]
    if math.isfinite(kind.lo):
        values.append(str(kind.lo) if getattr(kind, "lo_open", False) else str(kind.lo - 1))
    if math.isfinite(kind.hi):
        values.append(str(kind.hi * 2 + 1))
    return values


def cases():
    for command, module in COMMANDS.items():
        yield pytest.param(command, module, id=command)


@pytest.mark.parametrize("command,module", cases())
def test_every_option_refuses_bad_values_in_one_line_and_writes_nothing(command, module, tmp_path, monkeypatch, capsys):
    parser = parser_of(module, monkeypatch)
    checked = 0
    for action in parser._actions:
        if not action.option_strings:
            continue
        for value in bad_values(action, tmp_path):
            before = sorted(tmp_path.rglob("*"))
            argv = [action.option_strings[0], *([value] * (action.nargs if isinstance(action.nargs, int) else 1))]
            if module.endswith("train_elm"):
                argv = ["--front-end", "skin", *argv]
            with pytest.raises(SystemExit) as exit_:
                importlib.import_module(module).main(argv)
            err = capsys.readouterr().err
            lines = err.strip().splitlines()
            assert exit_.value.code == 2, (command, argv, err)
            assert len(lines) == 1 and "Traceback" not in err, (command, argv, err)
            assert action.option_strings[0] in lines[0] or action.dest in lines[0], (command, argv, err)
            assert sorted(tmp_path.rglob("*")) == before, (command, argv)
            checked += 1
    assert checked >= 2, f"{command}: no typed option found"
