"""core.numeric: transcendental functions whose bits do not depend on where arrays lie."""
import numpy as np
import pytest

from core import numeric as N

FUNCTIONS = [(N.arctan2, np.arctan2, 2), (N.arccos, np.arccos, 1), (N.arcsin, np.arcsin, 1),
             (N.arctan, np.arctan, 1), (N.exp, np.exp, 1), (N.cbrt, np.cbrt, 1)]


@pytest.mark.parametrize("ours, theirs, nargs", FUNCTIONS)
def test_the_same_bits_wherever_the_inputs_and_output_lie(ours, theirs, nargs):
    rng = np.random.default_rng(0)
    values = rng.uniform(-0.9, 0.9, (241, 3))
    far = np.empty(241 + 64)[32:32 + 241]              # an output far from any input
    theirs(*(values[:, 1].copy(), values[:, 0].copy())[:nargs], out=far)
    got = set()
    for gap in range(4):     # inputs as columns of one buffer, whatever follows them in memory
        buf = np.empty(4 * 241 + gap + 8)
        cols = buf[:3 * 241].reshape(241, 3)
        cols[:] = values
        np.copyto(buf[3 * 241 + gap:4 * 241 + gap], 0.5)
        got.add(ours(*(cols[:, 1], cols[:, 0])[:nargs]).tobytes())
        got.add(ours(*(cols[:, 1].copy(), cols[:, 0].copy())[:nargs]).tobytes())
    assert got == {far.tobytes()}
    assert np.ndim(ours(*(0.5, 0.25)[:nargs])) == 0          # scalars in, a scalar out
    assert ours(*(0.5, 0.25)[:nargs]) == theirs(*(0.5, 0.25)[:nargs])


def test_numpy_alone_can_give_other_bits_for_an_output_next_to_its_input():
    # why core.numeric exists; numpy's vectorised path is not taken everywhere (it needs
    # AVX-512 here), so this only records what happens, and checks the padded output agrees
    values = np.random.default_rng(1).uniform(-1, 1, 241)
    buf = np.empty(2 * 241 + 8)
    buf[:241] = values
    np.arctan2(buf[:241], 0.3, out=buf[241:482])          # output right after the input
    assert np.allclose(buf[241:482], N.arctan2(values, 0.3), rtol=0, atol=1e-15)
