import pathlib

import pytest

import rwiv

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture
def small():
    """A 10-element cable, 5 s: fast enough for many calls."""
    p = rwiv.Params()
    p.cable.elements = 10
    p.simulation.duration_s = 5.0
    return p
