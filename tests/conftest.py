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
