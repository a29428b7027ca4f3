"""The shipped DQN checkpoints: they load, carry a model card, and steer the training distribution greedily.

Ten fixed held-out seeds (1 000 000 .. 1 000 009, disjoint from training) per checkpoint keep this fast; the model
cards report the 200-seed figures.  For ``dqn-dynamic`` the thresholds are issue 5's dynamic target (>= 90 %
success) taken to ten episodes: at most one failure.  Neither static network reaches the static target (>= 95 %
success, no collision; see their model cards), so they are held to a floor far above random (which reaches the
goal in about 3 % of episodes): at least 6 of 10.
Every shipped network must also reproduce, seed by seed, the outcomes its model card's evaluation recorded.
"""

from __future__ import annotations

import json

import pytest

torch = pytest.importorskip("torch")


from marinetraffic.baselines.dqn.checkpoint import SHIPPED_DIR, load_checkpoint  # noqa: E402
from marinetraffic.baselines.dqn.evaluate import (Evaluation, card_notes, evaluate, held_out_seeds,  # noqa: E402
                                                  model_card)
from marinetraffic.baselines.dqn.policy import DQNPolicy  # noqa: E402

SEEDS = held_out_seeds(10)
# name: (scenario observation size, minimum successes of 10, maximum collisions of 10)
SHIPPED = {
    "dqn-dynamic": (9, 9, 1),  # Table 1 as written meets the dynamic target, so it is the shipped dqn-dynamic
    # The static networks fall short of the static target (see their cards): held to the far-above-random floor.
    "dqn-static": (7, 6, 4),
    "dqn-paper-static": (7, 6, 4),
    # Issue 13's networks: held to what their 200-seed evaluations recorded on these ten seeds (the seed-by-seed
    # check below is the stronger one); their cards say which of issue 13's targets they meet.
    "dqn-static-plus": (7, 9, 1),
    "dqn-dynamic-plus": (63, 7, 2),  # neighbours observation, on encounter-dynamic-v1: short of its target (card)
}


@pytest.mark.parametrize("name", sorted(SHIPPED))
def test_shipped_checkpoint_loads_with_model_card(name):
    ckpt = load_checkpoint(name, kind="policy")
    assert ckpt.observation_size == SHIPPED[name][0]
    assert ckpt.config.name.endswith(name.removeprefix("dqn-").removeprefix("paper-"))
    card = (SHIPPED_DIR / f"{name}.md").read_text()
    assert f"`{name}`" in card and "wall time" in card and f"seed {ckpt.seed}" in card.replace("Run seed", "seed")
    assert (SHIPPED_DIR / f"{name}.png").stat().st_size > 10_000
    evaluation = json.loads((SHIPPED_DIR / f"{name}.eval.json").read_text())
    assert evaluation["seeds"] == held_out_seeds(200)
    rate = evaluation["counts"]["goal"] / evaluation["episodes"]
    assert f"{rate:.1%}" in card  # the card reports the stored evaluation


@pytest.mark.parametrize("name", sorted(SHIPPED))
def test_model_card_is_what_the_generator_writes(name):
    # Cards are generated (evaluate.ship / refresh_card), never edited by hand: the stored evaluation and the card's
    # notes give back the card byte for byte.
    card = (SHIPPED_DIR / f"{name}.md").read_text()
    evaluation = Evaluation(**json.loads((SHIPPED_DIR / f"{name}.eval.json").read_text()))
    assert model_card(name=name, ckpt=load_checkpoint(name), evaluation=evaluation, plot_name=f"{name}.png",
                      notes=card_notes(card)) == card
    assert "marinetraffic.baselines.dqn.policy.DQNPolicy" in card


@pytest.mark.parametrize("name", sorted(SHIPPED))
def test_shipped_checkpoint_steers_held_out_seeds(name):
    _, min_success, max_collisions = SHIPPED[name]
    policy = DQNPolicy(name)
    first = evaluate(policy, policy.checkpoint.config.evaluation_scenario, SEEDS)
    assert first.episodes == len(SEEDS)
    # The checkpoint still does, seed by seed, what its model card's 200-seed evaluation recorded.
    stored = json.loads((SHIPPED_DIR / f"{name}.eval.json").read_text())
    recorded = {end: sorted(s for s in seeds if s in SEEDS) for end, seeds in stored["failures"].items()}
    assert {end: sorted(seeds) for end, seeds in first.failures.items()} == \
        {end: seeds for end, seeds in recorded.items() if seeds}
    assert first.counts["goal"] >= min_success, first.summary()
    assert first.counts["collision"] <= max_collisions, first.summary()
    again = evaluate(DQNPolicy(name), policy.checkpoint.config.evaluation_scenario, SEEDS)
    assert again.counts == first.counts and again.mean_return == first.mean_return  # deterministic


def test_refresh_card_rewrites_the_generated_part_and_keeps_the_notes(tmp_path, monkeypatch):
    import shutil
    from dataclasses import asdict

    from marinetraffic.baselines.dqn import checkpoint, evaluate as evaluate_module

    name = "dqn-dynamic"
    shutil.copyfile(SHIPPED_DIR / f"{name}.pt", tmp_path / f"{name}.pt")
    monkeypatch.setattr(checkpoint, "SHIPPED_DIR", tmp_path)
    # A stored evaluation on three seeds (the shipped one has 200) keeps this fast.
    ckpt = load_checkpoint(name)
    scenario = ckpt.config.evaluation_scenario
    stored = evaluate(DQNPolicy(name), scenario, SEEDS[:3])
    stored.doomed = evaluate_module.doomed_seeds(scenario, stored.seeds)
    (tmp_path / f"{name}.eval.json").write_text(json.dumps(asdict(stored)))
    notes = "\n## Verdict\nkept as written.\n"
    card = model_card(name=name, ckpt=ckpt, evaluation=stored, plot_name=f"{name}.png", notes=notes)
    (tmp_path / f"{name}.md").write_text(card.replace("marinetraffic.baselines.dqn.policy", "baselines.dqn.policy"))
    evaluate_module.refresh_card(name)
    assert (tmp_path / f"{name}.md").read_text() == card
    assert card_notes(card) == notes
    # A checkpoint that no longer reproduces its stored evaluation is not given a fresh card.
    tampered = {**asdict(stored), "mean_return": stored.mean_return + 1.0}
    (tmp_path / f"{name}.eval.json").write_text(json.dumps(tampered))
    with pytest.raises(ValueError, match="no longer reproduces its stored evaluation"):
        evaluate_module.refresh_card(name)
