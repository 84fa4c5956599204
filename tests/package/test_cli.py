"""The command line: the user's commands at the top level and the rules' stages under `stage`,
one flag name for one meaning with help on every flag, exit codes in --help, and errors as one
line and an exit code, not a traceback."""

from __future__ import annotations

import argparse

import pytest

from graspfactory.cli import EXIT_CODES, STAGES, build_parser, main

USER_COMMANDS = {"manifest", "evaluate-grasps", "audit", "frames", "show", "report", "diff", "stats", "mesh-metrics", "acronym-export",
                 "acronym-import", "benchmark", "benchmark-table", "train", "make-parts"}


def _subparsers(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    (sub,) = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    return dict(sub.choices)


def _every_parser():
    top = build_parser()
    yield "graspfactory", top
    for name, p in _subparsers(top).items():
        yield name, p
        if name == "stage":
            for stage, q in _subparsers(p).items():
                yield f"stage {stage}", q


def test_the_users_commands_at_the_top_and_the_stages_under_stage():
    top = _subparsers(build_parser())
    assert set(top) == USER_COMMANDS | {"stage"}
    assert set(_subparsers(top["stage"])) == set(STAGES)


def test_every_flag_has_help_and_outputs_are_named_out():
    for name, p in _every_parser():
        for a in p._actions:
            if isinstance(a, (argparse._HelpAction, argparse._SubParsersAction)):
                continue
            assert a.help, f"{name}: {a.option_strings or a.dest} has no help"
            for opt in a.option_strings:
                assert opt not in ("--out-dir", "--lists", "--recording", "--dataset-manifest"), (name, opt)
                if opt == "--gripper":
                    assert "built-in" in a.help, (name, a.help)  # a folder or a built-in name, everywhere
                if opt == "--threads":
                    assert "worker processes" in a.help, (name, a.help)


def test_help_describes_the_tool_and_its_exit_codes(capsys):
    with pytest.raises(SystemExit) as e:
        main(["--help"])
    out = capsys.readouterr().out
    assert e.value.code == 0 and "exit codes:" in out and EXIT_CODES.splitlines()[1] in out
    assert "parses arguments" not in out and "stage <name>" in out
    stage = dict(_every_parser())["stage evaluate"]
    assert "SAPIEN" not in (stage.description or "") and "evaluate.engine" in stage.description
    with pytest.raises(SystemExit) as e:
        main(["--version"])
    assert e.value.code == 0 and capsys.readouterr().out.startswith("graspfactory ")


def test_a_bad_config_is_one_line_naming_the_key_and_the_constraint(tmp_path, capsys):
    (tmp_path / "bad.yaml").write_text("collide:\n  clearance: -0.1\n")
    rc = main(["stage", "decompose", "--mesh", str(tmp_path / "none.zarr"), "--object", "x", "--out",
               str(tmp_path / "o.zarr"), "--config", str(tmp_path / "bad.yaml")])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1, err
    assert "collide/clearance" in err[0] and "(schema: minimum)" in err[0] and str(tmp_path / "bad.yaml") in err[0]
    (tmp_path / "typo.yaml").write_text("evaluat:\n  friction: 0.5\n")
    rc = main(["stage", "decompose", "--mesh", "m", "--object", "x", "--out", str(tmp_path / "o.zarr"),
               "--config", str(tmp_path / "typo.yaml")])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and "evaluat: not a key" in err[0], err


def test_a_gripper_is_a_folder_or_a_builtin_name(tmp_path, capsys):
    from graspfactory.errors import InputError
    from graspfactory.grippers import builtin_gripper_root, find_gripper, load_gripper

    assert load_gripper(find_gripper("robotiq_2f85")).name == "robotiq_2f85"
    folder = builtin_gripper_root() / "franka_panda"
    assert find_gripper(folder) == folder and find_gripper(str(folder / "gripper.yaml")) == folder / "gripper.yaml"
    with pytest.raises(InputError, match="built-in: franka_panda, robotiq_2f85"):
        find_gripper("schunk")
    rc = main(["acronym-export", str(tmp_path / "d.zarr"), "--out", str(tmp_path / "o"), "--gripper", "schunk"])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and err == ["graspfactory: error: gripper 'schunk': no such folder, nor a built-in gripper "
                               "(built-in: franka_panda, robotiq_2f85)"]
