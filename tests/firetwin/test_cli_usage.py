"""CLI usage: every --help, bad flag values, unknown commands and missing files give exit 2 and one line."""
from __future__ import annotations

import pytest

from firetwin.cli import build_parser, main

COMMANDS = ("run", "plan", "simulate", "import", "layers", "scene")


def test_top_level_help_lists_every_command(capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["--help"])
    assert exit_info.value.code == 0
    out = capsys.readouterr().out
    for command in COMMANDS:
        assert command in out


@pytest.mark.parametrize("command", COMMANDS)
def test_every_subcommand_has_help(command, capsys):
    with pytest.raises(SystemExit) as exit_info:
        main([command, "--help"])
    assert exit_info.value.code == 0
    out = capsys.readouterr().out
    assert f"usage: firetwin {command}" in out
    assert "--units" in out and "--verbose" in out


def test_run_help_documents_the_main_flags(capsys):
    with pytest.raises(SystemExit):
        main(["run", "--help"])
    out = capsys.readouterr().out
    for flag in ("--start", "--dock", "--goal", "--probe", "--cell", "--safety", "--robot", "--moves", "--smoothing",
                 "--no-sim", "--out", "--json", "--fail-on"):
        assert flag in out, flag


@pytest.mark.parametrize(
    ("argv", "flag"),
    [
        (["run", "--cell", "abc"], "--cell"),
        (["run", "--cell", "0"], "--cell"),
        (["run", "--safety", "-5cm"], "--safety"),
        (["run", "--robot", "70by60"], "--robot"),
        (["run", "--robot", "10x10cm"], "--robot"),
        (["run", "--robot", "70x600cm"], "--robot"),
        (["run", "--start", "1"], "--start"),
        (["run", "--moves", "6"], "--moves"),
        (["plan", "--smoothing", "bezier"], "--smoothing"),
        (["run", "--dt", "-1"], "--dt"),
        (["run", "--start", "1,1", "--dock", "A"], "--dock"),
        (["run", "--fail-on", "speed>3"], "--fail-on"),
        (["run", "--fail-on", "time>soon"], "--fail-on"),
    ],
)
def test_bad_flag_values_exit_2_with_one_line_naming_the_flag(argv, flag, capsys):
    code = main(argv)
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1 and err.startswith("firetwin: ")
    assert flag in err
    assert "Traceback" not in err


def test_no_command_prints_help_and_exits_2(capsys):
    assert main([]) == 2
    assert "usage: firetwin" in capsys.readouterr().err


def test_unknown_command_exits_2(capsys):
    assert main(["fly"]) == 2
    assert "invalid choice" in capsys.readouterr().err


@pytest.mark.parametrize("command", ["import", "layers"])
def test_missing_file_exits_2_naming_it(command, tmp_path, capsys):
    missing = tmp_path / "nope.dxf"
    assert main([command, str(missing)]) == 2
    err = capsys.readouterr().err
    assert str(missing) in err and err.count("\n") == 1


def test_simulate_rejects_a_bad_path_file(tmp_path, capsys):
    path = tmp_path / "path.csv"
    path.write_text("x,y\n1,2\nthree,4\n")
    assert main(["simulate", str(path)]) == 2
    assert "path.csv:3" in capsys.readouterr().err


def test_scene_needs_a_known_format(tmp_path, capsys):
    assert main(["scene", "--export", str(tmp_path / "scene.stl")]) == 2
    assert ".glb or .obj" in capsys.readouterr().err


def test_parser_defaults_match_the_readme():
    args = build_parser().parse_args(["run"])
    assert args.cell == 0.10 and args.safety == 0.15 and args.robot == (0.70, 0.60)
    assert args.moves == "8-safe" and args.smoothing == "inflection-floyd" and str(args.out) == "firetwin-report"


@pytest.mark.parametrize("value", ["nan", "inf", "north"])
def test_simulate_start_heading_must_be_a_finite_number(value, tmp_path, capsys):
    path = tmp_path / "p.csv"
    path.write_text("1,1\n2,2\n")
    assert main(["simulate", str(path), "--start-heading", value]) == 2
    assert "--start-heading" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("content", "needle"),
    [
        ('{"paths": {"smoothed": {"waypoints_m": [[5, 5], [6, 6]]}}, "input": {"file": 5}}', "input.file"),
        ('{"paths": {"smoothed": {"waypoints_m": [[1, 2, 3], [4, 5, 6]]}}}', "[x, y] pair"),
        ('[[true, false], [1, 1]]', "[x, y] pair"),
        ('{"paths": {}}', "paths.smoothed.waypoints_m"),
        ('[[1, 1]]', "at least two"),
        ('{"paths": {"smoothed": {"waypoints_m": 7}}}', "list of [x, y]"),
        ('{"paths": {"smoothed": {"waypoints_m": [[5, 5], [6, 6]]}}, "params": {"safety_m": -1}}', "params.safety_m"),
        ('{"paths": {"smoothed": {"waypoints_m": [[5, 5], [6, 6]]}}, "params": {"dt_s": "fast"}}', "params.dt_s"),
    ],
)
def test_simulate_rejects_malformed_path_json(content, needle, tmp_path, capsys):
    path = tmp_path / "path.json"
    path.write_text(content)
    assert main(["simulate", str(path)]) == 2
    err = capsys.readouterr().err
    assert needle in err and err.count("\n") == 1


def test_layers_lists_a_unitless_drawing_without_obstacles(tmp_path, capsys):
    import ezdxf

    doc = ezdxf.new("R2010")
    doc.header["$INSUNITS"] = 0
    doc.modelspace().add_line((0, 0), (10, 0), dxfattribs={"layer": "Outline"})
    path = tmp_path / "outline.dxf"
    doc.saveas(path)
    assert main(["layers", str(path)]) == 0
    captured = capsys.readouterr()
    out, err = captured.out, captured.err
    assert "Outline" in out and "unassigned" in out and "units none" in out
    assert "warning:" in err and "--obstacle-layers" in err  # warnings go to stderr, one line each
    assert main(["import", str(path)]) == 2
    assert "--units" in capsys.readouterr().err


def test_an_unexpected_exception_is_one_line_and_verbose_shows_the_traceback(monkeypatch, capsys):

    def broken(_args):
        raise TypeError("something nobody foresaw")

    import firetwin.commands.layers as layers_command

    monkeypatch.setattr(layers_command, "layers_command", broken)
    assert main(["layers", "x.dxf"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "internal error" in err and "something nobody foresaw" in err
    assert main(["layers", "x.dxf", "--verbose"]) == 2
    assert "Traceback" in capsys.readouterr().err
