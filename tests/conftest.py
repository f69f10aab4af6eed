import numpy as np
import pytest
import torch

torch.set_num_threads(1)


@pytest.fixture
def rng():
    return np.random.default_rng(12345)


@pytest.fixture
def world6():
    import normlab as nl

    return nl.paper_world("6x6")


@pytest.fixture
def world3():
    import normlab as nl

    return nl.paper_world("3x3")


@pytest.fixture
def interrupt_step(monkeypatch):
    """``interrupt_step(n)``: the n-th call of the episode step (``normlab.core.episode.advance``) raises
    KeyboardInterrupt; the earlier calls run as usual. ``monkeypatch.undo()`` takes it back."""
    import normlab as nl

    def install(n: int) -> None:
        real = nl.episode.advance
        calls = []

        def advance(*a, **k):
            calls.append(1)
            if len(calls) == n:
                raise KeyboardInterrupt
            return real(*a, **k)

        monkeypatch.setattr("normlab.core.episode.advance", advance)

    return install
