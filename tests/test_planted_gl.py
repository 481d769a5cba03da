"""Detection power of the moderngl backend's planted bugs (one line of generated GLSL each), on
llvmpipe: the moderngl half of tests/test_planted.py, in a file of its own so that `--dist
loadfile` runs it beside the numba half."""
import pytest

from tests.test_planted import GL_CASES, check_planted


@pytest.mark.parametrize("planted", GL_CASES, ids=lambda p: p.split(":")[1])
def test_planted_gl_bug_is_caught_by_its_features_only(planted, tmp_path):
    check_planted(planted, tmp_path)
