"""The plugin's components pass uqcore's conformance checks (run: pytest tests/)."""

import pytest
from uq_example_plugin.borehole import Borehole
from uq_example_plugin.halton import Halton

from uqcore.testing import MODEL_CHECKS, SAMPLER_CHECKS, check_model, check_sampler


def test_borehole_conforms():
    check_model(Borehole())


def test_halton_conforms():
    check_sampler(Halton())


# or one test per check, so that a failure names its check in the test id:
@pytest.mark.parametrize("check", MODEL_CHECKS + SAMPLER_CHECKS, ids=lambda c: c.__name__)
def test_each_check(check):
    check(Borehole() if check in MODEL_CHECKS else Halton())
