"""`vftwin validate` argument handling (no planning, no simulation)."""

from __future__ import annotations

import sys

import pytest

from vftwin.cli.campaign_cmds import resolve_targets
from vftwin.errors import NotFoundError

from .realstack import cli


def test_targets_expand_objects_and_keep_order() -> None:
    ids = resolve_targets(["square_prism/2", "square_prism"], None)
    assert ids[0] == "square_prism/2"
    assert len(ids) == len(set(ids)) and "square_prism/1" in ids
    assert resolve_targets([], None) is None
    with pytest.raises(NotFoundError):
        resolve_targets(["no_such_object"], None)
    with pytest.raises(NotFoundError):
        resolve_targets(["square_prism/99"], None)


@pytest.mark.parametrize(
    "args, message",
    [
        (["--noise", "nope"], "no noise profile 'nope'"),
        (["--executor", "dask"], "--executor must be one of local, ray"),  # the old name
        (["--pool", "dask"], "--pool must be one of local, ray"),
        (["--arm", "ur5"], "--arm must be one of panda, panda-dynamic, floating"),
        (["--address", "x:1"], "--address is for --pool ray"),
        (["no_such_object"], "no object 'no_such_object'"),
    ],
)
def test_bad_arguments_are_one_clear_line(tmp_path, args: list[str], message: str) -> None:
    r = cli("validate", *args, "--out", str(tmp_path / "c"), timeout=120)
    assert r.returncode == 2, r.stderr
    assert message in r.stderr and "Traceback" not in r.stderr
    assert r.stdout == ""


def test_ray_missing_is_a_clear_error(tmp_path, monkeypatch) -> None:
    from vftwin.campaign.ray_pool import import_ray
    from vftwin.errors import InputError

    monkeypatch.setitem(sys.modules, "ray", None)  # as if not installed
    with pytest.raises(InputError, match=r"pip install 'vftwin\[ray\]'"):
        import_ray()


def test_help_lists_the_options() -> None:
    r = cli("validate", "--help", timeout=120)
    assert r.returncode == 0
    for opt in ("--trials", "--noise", "--workers", "--pool", "--address", "--out",
                "--resume", "--json", "--arm", "--noise-dir", "--seed"):  # fmt: skip
        assert opt in r.stdout, opt


def test_progress_bar_shows_done_failures_and_eta(capsys) -> None:
    from vftwin.campaign import Progress
    from vftwin.cli.campaign_cmds import progress_bar

    with progress_bar(True) as update:
        update(Progress(total=10, done=4, failures=1, errors=2))
    err = capsys.readouterr().err
    assert "4/10" in err and "1 dropped" in err and "2 errors" in err and "ETA" in err
    with progress_bar(False) as update:
        update(Progress(total=10, done=4, failures=1, errors=2))
    assert capsys.readouterr().err == ""
