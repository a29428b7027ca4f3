"""Ctrl-C during ``train dqn``: the running episode finishes, a checkpoint is written, the resume command is
printed, and resuming from it gives the uninterrupted run."""

from __future__ import annotations

import shlex
import signal

import pytest

pytest.importorskip("torch")

from marinetraffic.baselines.dqn import config as cfgmod  # noqa: E402
from marinetraffic.baselines.dqn import train  # noqa: E402
from marinetraffic.baselines.dqn.checkpoint import load_checkpoint  # noqa: E402
from marinetraffic.baselines.dqn.train import TRAINING_CHECKPOINT, Trainer  # noqa: E402

SMALL = cfgmod.PAPER_STATIC.replace(name="test-interrupt", episodes=3, batch_size=16, learning_starts=16,
                                    buffer_size=500, sync_every=500, train_every=10)


def test_request_stop_checkpoints_between_episodes_and_resume_is_exact(tmp_path):
    whole = Trainer(SMALL, seed=5).run()

    trainer = Trainer(SMALL, seed=5, out=tmp_path)
    # Episode 1 has started when episode 0 is reported: it is the running episode that finishes first.
    trainer.run(lambda row: trainer.request_stop() if row["episode"] == 0 else None)
    assert trainer.episode == 2  # no sync point before episode 500: the checkpoint is the stop's own
    assert load_checkpoint(tmp_path / TRAINING_CHECKPOINT).episode == 2
    assert not (tmp_path / train.POLICY_CHECKPOINT).exists()
    resumed = Trainer(SMALL, seed=5, out=tmp_path, resume=True).run()
    assert [r["loss"] for r in resumed] == [r["loss"] for r in whole]
    assert [r["return"] for r in resumed] == [r["return"] for r in whole]


def test_ctrl_c_prints_the_resume_command_that_finishes_the_run(tmp_path, monkeypatch, capsys):
    monkeypatch.setitem(cfgmod.CONFIGS, "test-interrupt", SMALL)
    real_log = Trainer._log

    def log_then_ctrl_c(self, row):
        real_log(self, row)
        if row["episode"] == 0:
            signal.raise_signal(signal.SIGINT)  # as a Ctrl-C in the terminal

    monkeypatch.setattr(Trainer, "_log", log_then_ctrl_c)
    out = tmp_path / "run"
    code = train.cli_main(["--config", "test-interrupt", "--seed", "2", "--out", str(out), "--no-progress"])
    assert code == 130
    err = capsys.readouterr().err
    assert "stopping after the running episode(s)" in err and "2 of 3 episodes done" in err
    command = err.strip().splitlines()[-1].strip()
    assert command == (f"marinetraffic train dqn --config test-interrupt --seed 2 --out {shlex.quote(str(out))} "
                       "--resume")
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler  # restored

    monkeypatch.setattr(Trainer, "_log", real_log)
    assert train.cli_main(shlex.split(command)[3:] + ["--no-progress"]) == 0
    assert load_checkpoint(out / train.POLICY_CHECKPOINT).episode == 3
