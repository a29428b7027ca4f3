"""Items 4 and 13 of issue 15: a DQN checkpoint's header is validated (bounded) before any network is built, every
behaviour field is part of the policy version, and every refusal is a CheckpointError with a reason."""

from __future__ import annotations

import os
import zipfile

import pytest
import torch

from marinetraffic.baselines.dqn import checkpoint as ck
from marinetraffic.baselines.dqn import config as cfgmod
from marinetraffic.baselines.dqn.checkpoint import CheckpointError, load_checkpoint
from marinetraffic.baselines.dqn.policy import DQNPolicy
from marinetraffic.baselines.dqn.train import TRAINING_CHECKPOINT, Trainer, cli_main

SMALL = cfgmod.PAPER_STATIC.replace(name="hostile-small", episodes=2, batch_size=16, learning_starts=16,
                                    buffer_size=200, sync_every=2, train_every=10)


@pytest.fixture(scope="module")
def shipped():
    data = torch.load(ck.resolve("dqn-static"), map_location="cpu", weights_only=True)
    return data


def _forged(tmp_path, data, **changes) -> str:
    forged = dict(data)
    for key, value in changes.items():
        if key.startswith("config."):
            forged["config"] = {**forged["config"], key[len("config."):]: value}
        else:
            forged[key] = value
    path = tmp_path / f"forged-{len(os.listdir(tmp_path))}.pt"
    torch.save(forged, path)
    return str(path)


def _refused(path, *fragments):
    with pytest.raises(CheckpointError) as info:
        load_checkpoint(path)
    for fragment in fragments:
        assert fragment in info.value.reason, info.value.reason
    return info.value


def test_the_shipped_checkpoints_still_load():
    for name in ck.shipped_names():
        policy = DQNPolicy(name)
        # the Table 1 networks are version 1, the DQN-plus ones (issue 13) version 2
        assert policy.action == "paper" and policy.version.startswith("2+" if name.endswith("-plus") else "1+")


@pytest.mark.parametrize("changes, fragment", [
    ({"action": "continuous"}, "action mode"),
    ({"action": "continuous", "config.action": "continuous"}, "action mode"),
    ({"config.action": "continuous"}, "action mode"),
    ({"action": 3}, "action mode"),
    ({"observation": "neighbours"}, "observation mode"),
    ({"observation": "no-such-mode"}, "observation mode"),
    ({"action_size": 4}, "action_size"),
    ({"action_size": True}, "action_size"),
    ({"observation_size": 10**9}, "observation_size"),
    ({"observation_size": -1}, "observation_size"),
    ({"observation_names": ["d_c"] * 6}, "observation_names"),
    ({"observation_names": "d_c"}, "observation_names"),
    ({"seed": True}, "'seed'"),
    ({"seed": -3}, "'seed'"),
    ({"episode": 1.5}, "'episode'"),
    ({"format_version": True}, "format_version"),
    ({"kind": ["policy"]}, "unknown kind"),
    ({"config.hidden": [20000, 20000]}, "hidden"),
    ({"config.hidden": [-5]}, "hidden"),
    ({"config.hidden": [0]}, "hidden"),
    ({"config.hidden": []}, "hidden"),
    ({"config.hidden": [True, 128]}, "hidden"),
    ({"config.hidden": [128.0, 128]}, "hidden"),
    ({"config.hidden": [128] * 9}, "hidden"),
    ({"config.activation": "sigmoid"}, "activation"),
    ({"config.episodes": "many"}, "episodes"),
    ({"config.gamma": float("nan")}, "gamma"),
    ({"config.scale_observations": 1}, "scale_observations"),
    ({"config": "not a dict"}, "config"),
    ({"config.extra_field": 1}, "unknown config fields"),
    ({"config.hidden": [64, 64]}, "do not match"),
])
def test_forged_headers_are_refused_with_a_reason(tmp_path, shipped, changes, fragment):
    _refused(_forged(tmp_path, shipped, **changes), fragment)


def test_no_network_is_built_before_the_header_is_checked(tmp_path, shipped, monkeypatch):
    built = []
    real = ck.QNetwork

    def spy(*args, **kwargs):
        built.append(args)
        return real(*args, **kwargs)

    monkeypatch.setattr(ck, "QNetwork", spy)
    _refused(_forged(tmp_path, shipped, **{"config.hidden": [20000, 20000]}), "hidden")
    _refused(_forged(tmp_path, shipped, **{"config.hidden": [256, 256]}), "do not match")
    assert built == []
    load_checkpoint("dqn-static")
    assert built == []  # validating a good file builds nothing either; .network() does, on demand


def test_weights_of_another_type_or_non_finite_are_refused(tmp_path, shipped):
    model = dict(shipped["model"])
    model["layers.0.bias"] = model["layers.0.bias"].double()
    _refused(_forged(tmp_path, shipped, model=model), "float64")
    model = dict(shipped["model"])
    model["layers.0.bias"] = torch.full_like(model["layers.0.bias"], float("nan"))
    _refused(_forged(tmp_path, shipped, model=model), "non-finite")
    _refused(_forged(tmp_path, shipped, model={"layers.0.weight": 3}), "state dict of tensors")


def test_the_version_covers_every_behaviour_field(tmp_path, shipped):
    base = DQNPolicy("dqn-static")
    same = DQNPolicy(_forged(tmp_path, shipped))
    assert same.version == base.version
    relu = DQNPolicy(_forged(tmp_path, shipped, **{"config.activation": "relu"}))
    names = list(shipped["observation_names"])
    swapped = DQNPolicy(_forged(tmp_path, shipped, observation_names=[names[1], names[0], *names[2:]]))
    static = DQNPolicy(_forged(tmp_path, shipped, observation="paper-static",
                               **{"config.observation": "paper-static"}))
    versions = {base.version, relu.version, swapped.version, static.version}
    assert len(versions) == 4, versions


def _zip_with_extra(tmp_path, name, *, compress, payload):
    path = tmp_path / name
    with open(ck.resolve("dqn-static"), "rb") as src:
        path.write_bytes(src.read())
    with zipfile.ZipFile(path, "a", compression=compress) as zf:
        zf.writestr("archive/extra.bin", payload)
    return path


def test_compressed_or_oversized_zip_members_are_refused_before_inflating(tmp_path):
    bomb = _zip_with_extra(tmp_path, "bomb.pt", compress=zipfile.ZIP_DEFLATED, payload=b"\0" * (32 << 20))
    assert bomb.stat().st_size < 1 << 20
    _refused(bomb, "compressed")
    # A stored member whose declared size is forged above the archive's size (the local and central headers).
    forged = tmp_path / "forged-size.pt"
    data = bytearray(_zip_with_extra(tmp_path, "plain.pt", compress=zipfile.ZIP_STORED, payload=b"x" * 100)
                     .read_bytes())
    with zipfile.ZipFile(tmp_path / "plain.pt") as zf:
        info = zf.getinfo("archive/extra.bin")
    central = data.rfind(b"PK\x01\x02", 0, len(data))
    assert data[central + 46:central + 46 + len(info.filename)] == info.filename.encode()
    data[central + 24:central + 28] = (0xFFFFFFF0).to_bytes(4, "little")  # uncompressed size: about 4 GiB
    forged.write_bytes(bytes(data))
    _refused(forged, "declares 4294967280 bytes")


def test_special_and_huge_files_are_refused_by_type_and_size(tmp_path):
    os.mkfifo(tmp_path / "pipe.pt")
    _refused(tmp_path / "pipe.pt", "not a regular file")
    big = tmp_path / "big.pt"
    with open(big, "wb") as fh:
        fh.write(b"PK\x03\x04")
        fh.truncate(300 << 20)
    _refused(big, "above the limit")
    if os.path.exists("/dev/zero"):
        os.symlink("/dev/zero", tmp_path / "zero.pt")
        _refused(tmp_path / "zero.pt", "not a regular file")


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("hostile-dqn")
    Trainer(SMALL, seed=3, out=out).run()
    return out


@pytest.mark.parametrize("damage", ["rng", "counters", "history", "replay", "target"])
def test_resume_from_a_damaged_training_checkpoint_is_a_checkpoint_error(run, tmp_path, damage):
    data = torch.load(run / TRAINING_CHECKPOINT, map_location="cpu", weights_only=True)
    if damage == "rng":
        data["rng"] = {"explore": {"bit_generator": "nonsense"}, "replay": 3}
    elif damage == "counters":
        data["counters"] = {"env_steps": "x", "gradient_steps": 1, "wall_s": 0.0}
    elif damage == "history":
        data["history"] = 5
    elif damage == "replay":
        data["replay"] = {"obs": torch.zeros(3)}
    else:
        data["target_model"] = {"layers.0.weight": torch.zeros(3)}
    folder = tmp_path / damage
    folder.mkdir()
    torch.save(data, folder / TRAINING_CHECKPOINT)
    with pytest.raises(CheckpointError):
        Trainer(SMALL, seed=3, out=folder, resume=True)


@pytest.mark.parametrize("content", [b"", b"garbage", b"{\"format\": 1}", b"PK\x03\x04broken"])
def test_train_resume_cli_reports_a_bad_last_pt_without_a_traceback(tmp_path, capsys, content):
    (tmp_path / TRAINING_CHECKPOINT).write_bytes(content)
    code = cli_main(["--config", "static", "--out", str(tmp_path), "--resume", "--no-progress"])
    err = capsys.readouterr().err
    assert code == 2 and "not a usable marinetraffic DQN checkpoint" in err and "Traceback" not in err


@pytest.mark.parametrize("content", [b"garbage", b"PK\x03\x04broken"])
def test_run_and_load_policy_report_a_bad_checkpoint_without_a_traceback(tmp_path, capsys, content):
    from marinetraffic.cli import main
    from marinetraffic.policies import PolicyError, load_policy

    bad = tmp_path / "bad.pt"
    bad.write_bytes(content)
    with pytest.raises(PolicyError, match="not a usable marinetraffic DQN checkpoint"):
        load_policy("dqn", checkpoint=str(bad))
    code = main(["run", "head-on-v1", "--policy", "dqn", "--policy-option", f"checkpoint={bad}"])
    err = capsys.readouterr().err
    assert code == 2 and "not a usable marinetraffic DQN checkpoint" in err and "Traceback" not in err
