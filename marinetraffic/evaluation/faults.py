"""Policy faults during an evaluation: one clear report, whichever backend ran the episode.

:func:`guarded_episode` plays one episode and turns anything that goes wrong inside it into an
:class:`EpisodeFailure` naming the policy, the scenario, the seed and the step: an exception in the policy's
``reset`` or ``act`` (or in the env, checking the actions it returned: a NaN, a missing agent), ``sys.exit`` inside
the policy (``SystemExit`` used to end the whole evaluation with exit code 0 and no result), and the per-episode
time limit.  ``KeyboardInterrupt`` is the user's, and passes.

The time limit is a ``SIGALRM`` timer raising :class:`EpisodeTimeout` in the process that plays the episode:
the serial backend's own process (when it runs in the main thread on a POSIX system) and every local worker; a
policy stuck in Python code (a loop, a ``sleep``) is stopped between two bytecodes.  The process backend also keeps
a hard deadline of its own in the parent (:data:`HARD_DEADLINE_FACTOR`), for a worker stuck in C code that never
returns to Python.  On Ray the timer runs when the task runs in its worker's main thread.  :class:`EpisodeTimeout`
derives from ``BaseException`` so that a policy's ``except Exception`` cannot swallow it.
"""

from __future__ import annotations

import contextlib
import signal
import threading

DEFAULT_EPISODE_TIMEOUT_S = 600.0
HARD_DEADLINE_FACTOR = 2.0
"""The process backend's parent ends a run whose episode has been in a worker for longer than
``HARD_DEADLINE_FACTOR * timeout + HARD_DEADLINE_MARGIN_S`` (an episode may wait behind another, and the first ones
behind the workers' start-up)."""
HARD_DEADLINE_MARGIN_S = 120.0
_REASON_CHARS = 300


class EpisodeTimeout(BaseException):
    """The per-episode time limit ran out (raised by the alarm inside the episode)."""


class EpisodeFailure(RuntimeError):
    """An episode could not be played to its end because of the policy (or its worker died)."""

    def __init__(self, policy: str, scenario_id: str | None, seed: int | None, step: int | None, reason: str):
        self.policy, self.scenario_id, self.seed, self.step, self.reason = policy, scenario_id, seed, step, reason
        if scenario_id is None:
            where = ""
        else:
            at = "at reset" if step is None else f"at step {step}"
            where = f" on scenario {scenario_id} seed {seed} {at}"
        super().__init__(f"policy {policy} failed{where}: {reason}")

    def __reduce__(self):  # to cross process boundaries (pickle) with its fields
        return (type(self), (self.policy, self.scenario_id, self.seed, self.step, self.reason))


def _printable(text: str) -> str:
    text = "".join(c if c.isprintable() else " " for c in text)
    return text if len(text) <= _REASON_CHARS else text[:_REASON_CHARS - 3] + "..."


def describe(exc: BaseException, timeout_s: float | None = None, in_policy: bool | None = None) -> str:
    """The reason part of a failure message; ``in_policy``: raised inside the policy's own ``reset``/``act``
    (True), by the env or the runner with the actions it returned (False), or not known (None)."""
    if isinstance(exc, EpisodeTimeout):
        return (f"the episode did not finish within {timeout_s:g} s (--episode-timeout); the policy may never "
                "return")
    if isinstance(exc, SystemExit):
        return f"the policy called sys.exit({exc.code!r}); a policy must return actions, not end the process"
    message = str(exc)
    text = f"{type(exc).__name__}: {message}" if message else type(exc).__name__
    if in_policy is False:
        text = ("its actions were refused (an action for every live agent, from the action space): "
                + (f"no action for agent {message}" if isinstance(exc, KeyError) else text))
    elif in_policy:
        text = "it raised " + text
    return _printable(text)


class _Watched:
    """A policy seen through the step it is at: ``None`` until its ``reset`` returned, then the index of the step
    whose actions it is choosing (or that the env is playing)."""

    def __init__(self, policy):
        self._policy = policy
        self.step: int | None = None
        self.inside = False  # in the policy's own code right now
        self._calls = 0

    def __getattr__(self, name):
        return getattr(self._policy, name)

    def reset(self, seed=None):
        self.step, self._calls = None, 0
        self.inside = True
        result = self._policy.reset(seed)
        self.inside = False
        return result

    def act(self, observations, infos):
        self.step = self._calls
        self._calls += 1
        self.inside = True
        actions = self._policy.act(observations, infos)
        self.inside = False
        return actions


@contextlib.contextmanager
def time_limit(seconds: float | None):
    """Raise :class:`EpisodeTimeout` in this thread after ``seconds`` (no limit where there is no ``SIGALRM``
    timer or off the main thread)."""
    usable = (seconds is not None and seconds > 0 and hasattr(signal, "setitimer")
              and threading.current_thread() is threading.main_thread())
    if not usable:
        yield False
        return

    def on_alarm(signum, frame):
        raise EpisodeTimeout(seconds)

    previous = signal.signal(signal.SIGALRM, on_alarm)
    signal.setitimer(signal.ITIMER_REAL, float(seconds))
    try:
        yield True
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


def guarded_episode(play, policy, policy_label: str, scenario_id: str, seed: int, timeout_s: float | None):
    """``play(watched_policy)`` under the time limit; any failure becomes an :class:`EpisodeFailure`."""
    watched = _Watched(policy)
    try:
        with time_limit(timeout_s):
            return play(watched)
    except KeyboardInterrupt:
        raise
    except (Exception, SystemExit, EpisodeTimeout) as exc:
        raise EpisodeFailure(policy_label, scenario_id, int(seed), watched.step,
                             describe(exc, timeout_s, watched.inside)) from None
