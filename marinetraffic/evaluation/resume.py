"""What ``--resume`` relies on, verified before it is reused.

A checkpoint (``OUT.partial``) lists the finished episodes with their rows, thumbnails and the sha256 of each
episode's record file, and carries ``done_sha256``, the digest of that list in canonical JSON.  On resume:

- a checkpoint whose list does not match its digest was edited or damaged: it is refused (:class:`ResumeError`);
- an episode whose record is missing or no longer matches its digest is played again (the records are what a
  result's rows are audited against), and the caller is told how many;
- resuming from a finished result (no checkpoint) reuses nothing from the result itself: every episode's rows (and
  thumbnail) are recomputed from its record, whose metadata must name the same scenario, seed and policy; an
  episode without a readable record is played again, and a result whose rows differ from its records (edited) is
  refused.

The digests find edits and damage, not a forger who recomputes them: ``leaderboard check`` replays the records
for that.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path


class ResumeError(RuntimeError):
    """What ``--resume`` would reuse is inconsistent; the message says what and what to do."""


def done_digest(done: dict) -> str:
    """sha256 of the finished episodes in canonical JSON."""
    return hashlib.sha256(json.dumps(done, sort_keys=True, allow_nan=False).encode("utf-8")).hexdigest()


def file_digest(path: Path) -> str | None:
    try:
        return hashlib.sha256(Path(path).read_bytes()).hexdigest()
    except OSError:
        return None


def verified_checkpoint(done: dict, stored_digest, source: Path, records_dir, record_path) -> tuple[dict, int]:
    """The checkpoint's finished episodes that can be reused, and how many must be played again (record missing
    or changed).  ``record_path(records_dir, scenario_id, seed)`` places a record."""
    if stored_digest != done_digest(done):
        raise ResumeError(f"{source}: its finished episodes do not match their digest (edited or damaged); "
                          "delete it to start afresh")
    if records_dir is None:
        return done, 0
    kept = {}
    for key, outcome in done.items():
        digest = outcome.get("record_sha256") if isinstance(outcome, dict) else None
        path = record_path(records_dir, outcome["scenario_id"], outcome["seed"])
        if digest is not None and file_digest(path) == digest:
            kept[key] = outcome
    return kept, len(done) - len(kept)


def _same_rows(a: list[dict], b: list[dict]) -> bool:
    canon = lambda rows: json.dumps(sorted(rows, key=lambda r: r["agent"]), sort_keys=True)  # noqa: E731
    return canon(a) == canon(b)


def from_records(result, identity: dict, records_dir, record_path, thumbnail_seeds: dict) -> tuple[dict, int]:
    """The finished episodes of a finished ``result`` of the same run, rebuilt from their records; and how many
    episodes have no usable record (to play again).  Raises :class:`ResumeError` when a record's rows differ from
    the result's."""
    from . import metrics
    from .compact import episode_of, episode_to_json
    from .record import EpisodeRecord, RecordError
    from .results import _finite, thumbnail

    by_episode: dict[tuple, list[dict]] = {}
    for row in result.row_dicts():
        by_episode.setdefault((row["scenario_id"], row["seed"]), []).append(row)
    done: dict[str, dict] = {}
    missing = 0
    edited = []
    for (scenario_id, seed), rows in by_episode.items():
        path = record_path(records_dir, scenario_id, seed)
        try:
            data = Path(path).read_bytes()
            record = EpisodeRecord.from_bytes(data, str(path))
        except (OSError, RecordError):
            missing += 1
            continue
        meta = record.meta
        if (meta["scenario"]["id"] != scenario_id or int(meta["scenario"]["seed"]) != int(seed)
                or meta["scenario"]["content_hash"] != identity["scenarios"].get(scenario_id)
                or meta["policy"]["name"] != identity["policy"]["name"]
                or str(meta["policy"]["version"]) != identity["policy"]["version"]):
            missing += 1  # a record of another episode or policy: play this one again
            continue
        recomputed = [_finite(r.to_dict()) for r in metrics.evaluate_record(record)]
        if not _same_rows(recomputed, rows):
            edited.append(f"{scenario_id}@{seed}")
            continue
        done[f"{scenario_id}@{seed}"] = {
            "scenario_id": scenario_id, "seed": int(seed), "rows": recomputed,
            "thumbnail": thumbnail(record) if thumbnail_seeds.get(scenario_id) == seed else None,
            "record_sha256": hashlib.sha256(data).hexdigest(), "compact": episode_to_json(episode_of(record))}
    if edited:
        raise ResumeError(f"the rows of {len(edited)} episode(s) differ from their records ({', '.join(edited[:3])}"
                          f"{', ...' if len(edited) > 3 else ''}): the result was edited; delete it or run without "
                          "--resume")
    return done, missing
