"""One helper for unknown names (did you mean) and one for optional dependencies (the extra to install)."""

from __future__ import annotations

import sys

import pytest

from marinetraffic.extras import MissingExtra, require
from marinetraffic.names import did_you_mean, suggestions, unknown_name


def test_unknown_name_suggests_the_closest_and_lists_short_lists():
    message = unknown_name("policy", "sbmcp", ["los-pid", "sbmpc", "random"])
    assert message == "unknown policy 'sbmcp'; did you mean 'sbmpc'? (known: los-pid, random, sbmpc)"
    assert suggestions("KVLC2", ["kcs", "kvlcc2"]) == ["kvlcc2"]  # case does not matter
    assert did_you_mean("zzz", ["kcs", "kvlcc2"]) == ""
    many = [f"name-{i:02d}" for i in range(30)]
    assert "(known:" not in unknown_name("scenario", "name-1x", many, hint="`marinetraffic scenario list`")
    assert unknown_name("scenario", "qqq", many, hint="see the list").endswith("(see the list)")


def test_require_names_the_extra_for_a_missing_optional_package(monkeypatch):
    monkeypatch.setitem(sys.modules, "ray", None)  # `import ray` now fails as if it were not installed
    with pytest.raises(MissingExtra) as caught:
        require("ray", "the ray backend")
    assert str(caught.value) == "the ray backend needs ray, which is not installed: pip install 'marinetraffic[ray]'"


def test_require_lets_a_module_missing_inside_an_installed_package_through(tmp_path, monkeypatch):
    (tmp_path / "brokenpkg_for_test.py").write_text("import no_such_module_anywhere_xyz\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    with pytest.raises(ModuleNotFoundError) as caught:
        require("brokenpkg_for_test", "a test")
    assert not isinstance(caught.value, MissingExtra) and caught.value.name == "no_such_module_anywhere_xyz"


def _without_torch(monkeypatch):
    monkeypatch.setitem(sys.modules, "torch", None)
    for name in list(sys.modules):
        if name.startswith("marinetraffic.baselines.dqn"):
            monkeypatch.delitem(sys.modules, name)


def test_dqn_policy_without_torch_is_one_line_naming_the_rl_extra(monkeypatch, capsys):
    from marinetraffic.cli import main
    from marinetraffic.policies import PolicyError, load_policy

    _without_torch(monkeypatch)
    with pytest.raises(PolicyError, match=r"needs torch, which is not installed: pip install 'marinetraffic\[rl\]'"):
        load_policy("dqn-static")
    assert main(["run", "head-on-v1", "--policy", "dqn-static", "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("marinetraffic run: error: ") and len(err.strip().splitlines()) == 1
    assert "pip install 'marinetraffic[rl]'" in err and "ModuleNotFoundError" not in err


def test_train_dqn_without_torch_names_the_rl_extra(monkeypatch, capsys):
    from marinetraffic.cli import main

    _without_torch(monkeypatch)
    assert main(["train", "dqn", "--episodes", "1"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("marinetraffic train: error: ") and "pip install 'marinetraffic[rl]'" in err


def test_ray_backend_without_ray_names_the_extra(monkeypatch):
    from marinetraffic.evaluation import runner

    monkeypatch.setitem(sys.modules, "ray", None)
    with pytest.raises(runner.RunnerError, match=r"pip install 'marinetraffic\[ray\]'"):
        list(runner._run_ray([], 1))


def test_matplotlib_is_a_core_dependency():
    import tomllib
    from pathlib import Path

    project = tomllib.loads((Path(__file__).resolve().parents[2] / "pyproject.toml").read_text())["project"]
    assert any(dep.startswith("matplotlib") for dep in project["dependencies"])
