"""What every trainer logs (marinetraffic.trainlog): TensorBoard event files with ``--tensorboard [DIR]``, a clear
one-line error when the tensorboard extra is missing, and the training-curve PNG."""

from __future__ import annotations

import csv
import sys
from importlib import metadata

import numpy as np
import pytest

from marinetraffic.trainlog import CURVE_NAME, TENSORBOARD_DIR, tensorboard_argv, tensorboard_dir
from marinetraffic.viz.training_curves import Curve, Panel, moving_average, training_curves

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def _png_size(path) -> tuple[int, int]:
    data = path.read_bytes()
    assert data[:8] == PNG_SIGNATURE
    return int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")  # IHDR width, height


@pytest.fixture
def small_config(monkeypatch):
    pytest.importorskip("torch")
    from marinetraffic.baselines.dqn import config as cfgmod

    # The paper's static set-up, small enough that four episodes make gradient steps (a finite loss to log).
    small = cfgmod.PAPER_STATIC.replace(name="test-logs", episodes=4, batch_size=16, learning_starts=16,
                                        buffer_size=500, sync_every=2, train_every=10)
    monkeypatch.setitem(cfgmod.CONFIGS, "test-logs", small)
    return small


def test_tensorboard_option_resolves_against_the_output_folder(tmp_path):
    assert tensorboard_dir(None, tmp_path) is None
    assert tensorboard_dir("OUT/tensorboard", tmp_path) == tmp_path / TENSORBOARD_DIR
    assert tensorboard_dir(str(tmp_path / "tb"), tmp_path / "run") == tmp_path / "tb"
    assert tensorboard_argv("OUT/tensorboard") == ["--tensorboard"]
    assert tensorboard_argv("logs/tb") == ["--tensorboard", "logs/tb"]


def test_tiny_dqn_run_writes_tensorboard_events_and_the_training_curve(tmp_path, small_config, capsys):
    pytest.importorskip("tensorboard")
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    from marinetraffic.baselines.dqn import train
    from marinetraffic.cli import main

    out, tb = tmp_path / "run", tmp_path / "tb"
    assert main(["train", "dqn", "--config", "test-logs", "--seed", "3", "--out", str(out), "--tensorboard", str(tb),
                 "--no-progress"]) == 0
    assert f"TensorBoard {tb}" in capsys.readouterr().out
    assert list(tb.glob("events.out.tfevents.*"))

    events = EventAccumulator(str(tb))
    events.Reload()
    with open(out / train.LOG_NAME, newline="") as fh:
        rows = list(csv.DictReader(fh))
    returns = events.Scalars("episode/return")
    assert [e.step for e in returns] == [0, 1, 2, 3]
    np.testing.assert_allclose([e.value for e in returns], [float(r["return"]) for r in rows], rtol=1e-6)
    losses = {e.step: e.value for e in events.Scalars("train/loss")}
    logged = {int(r["episode"]): float(r["loss"]) for r in rows if r["loss"] != "nan"}
    assert logged and set(losses) == set(logged)  # episodes before the first gradient step have no loss point
    np.testing.assert_allclose([losses[k] for k in sorted(logged)], [logged[k] for k in sorted(logged)], rtol=1e-6)
    assert {"episode/steps", "episode/success_rate_100", "train/epsilon", "train/lr"} <= set(events.Tags()["scalars"])

    assert _png_size(out / CURVE_NAME) == (1100, 396)  # two 5 x 3.6 in panels at 110 dpi


def test_bare_tensorboard_option_writes_into_the_run_folder(tmp_path, small_config):
    pytest.importorskip("tensorboard")
    from marinetraffic.baselines.dqn import train

    out = tmp_path / "run"
    assert train.cli_main(["--config", "test-logs", "--episodes", "2", "--out", str(out), "--tensorboard",
                           "--no-progress"]) == 0
    assert list((out / TENSORBOARD_DIR).glob("events.out.tfevents.*"))
    assert (out / CURVE_NAME).stat().st_size > 0


def test_missing_tensorboard_fails_before_training_naming_the_extra(tmp_path, small_config, monkeypatch, capsys):
    from marinetraffic.baselines.dqn import train

    monkeypatch.setitem(sys.modules, "tensorboard", None)  # as if the package were not installed
    out = tmp_path / "run"
    assert train.cli_main(["--config", "test-logs", "--out", str(out), "--tensorboard", "--no-progress"]) == 2
    err = capsys.readouterr().err.strip()
    assert err == ("error: TensorBoard logging (--tensorboard) needs tensorboard, which is not installed: "
                   "pip install 'marinetraffic[tensorboard]'")
    assert not (out / train.LOG_NAME).exists()  # nothing was trained


def test_every_registered_trainer_offers_the_tensorboard_option(capsys):
    trainers = metadata.entry_points(group="marinetraffic.trainers")
    assert trainers, "no trainers registered: is the project installed?"
    for ep in trainers:
        try:
            main = ep.load()
        except ImportError as exc:
            pytest.skip(f"trainer {ep.name} needs an extra: {exc}")
        with pytest.raises(SystemExit) as stop:
            main(["--help"])
        assert stop.value.code == 0
        text = capsys.readouterr().out
        assert "--tensorboard [DIR]" in text, ep.name


def test_training_curves_draws_panels_and_rejects_bad_input(tmp_path):
    x = np.arange(1, 31)
    loss = np.r_[np.nan, np.nan, np.linspace(1.0, 0.1, 28)]
    loss[5] = 0.0  # not drawable on a log axis: left out, not an error
    path = training_curves(x, [Panel(Curve("loss", loss, log=True)),
                               Panel(Curve("return", np.sin(x)), twin=Curve("success", x % 2), twin_limits=(0, 1)),
                               Panel(Curve("steps", x * 2.0))],
                           tmp_path / "curves.png", title="t", xlabel="iteration", window=5)
    assert _png_size(path) == (1650, 396)
    with pytest.raises(ValueError, match="curve 'return' has 3 values for 30 x values"):
        training_curves(x, [Panel(Curve("return", [1, 2, 3]))], tmp_path / "bad.png", title="t", xlabel="x")
    with pytest.raises(ValueError, match="written as .png"):
        training_curves(x, [Panel(Curve("return", x))], tmp_path / "curves.svg", title="t", xlabel="x")
    assert not (tmp_path / "bad.png").exists()


def test_moving_average_skips_non_finite_values():
    np.testing.assert_allclose(moving_average([1, np.nan, 3, 5, np.inf], 2), [1, 1, 3, 4, 5])
    assert np.isnan(moving_average([np.nan, 1.0], 1)[0])
