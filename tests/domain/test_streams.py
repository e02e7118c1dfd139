"""The seed streams (aehrl_core/domain/streams.py): every stream drawn from a seed has a first spawn key of its own."""

from __future__ import annotations

import numpy as np

from aehrl_core.domain.streams import SPLITS, STREAMS, plan_seed, sample_seed


def test_every_stream_has_a_spawn_key_of_its_own():
    assert len(set(STREAMS.values())) == len(STREAMS)
    assert SPLITS.items() <= STREAMS.items()


def test_an_evaluations_draws_keep_their_numbers():
    # computed before plan_seed/sample_seed moved here from evaluate/runner.py (keys 3 and 4)
    assert (sample_seed(0, 1), plan_seed(0, 1)) == (1321936645, 2025564383)


def test_the_evaluation_draws_are_not_a_context_stream():
    key = lambda s, i: int(np.random.SeedSequence(0, spawn_key=(s, i)).generate_state(1)[0])  # noqa: E731
    contexts = {key(SPLITS[split], n) for split in SPLITS for n in range(5)}
    assert not contexts & {f(0, n) for f in (sample_seed, plan_seed) for n in range(5)}
