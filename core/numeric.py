"""numpy's transcendental functions, giving the same bits wherever their arrays lie in memory.

    from core import numeric as N
    N.arctan2(y, x); N.arccos(c); N.arcsin(s); N.arctan(t); N.exp(v); N.cbrt(v)

With AVX-512, numpy (1.26 here) computes these with a vectorised implementation, unless its
memory-overlap check sees the output touch an input. Then it uses a scalar one, which differs
in the last bit on about a quarter of the values. The check fires when a freshly allocated
output happens to lie right before or after an input, within 16 bytes, and that depends on the
heap. So the same call on the same values gave other bits now and then in one process: the
foot headings of `postprocess.plant_feet`, and the test that one request gives the same bits
twice failed about one CI run in seven. Each function here writes into an output with 64
bytes of its own on both sides, so the check always passes.
(Throwaway measurements: 241 values of arctan2 differed in 59 to 80 places when the output
was adjacent; sin, cos, log, tanh, power, hypot and complex exp never did.)
"""
import numpy as np

_PAD = 8                    # float64 elements on each side of the output: 64 bytes


def _apart(fn, *args):
    args = [np.asarray(a, dtype=np.float64) for a in args]
    shape = np.broadcast_shapes(*(a.shape for a in args))
    n = int(np.prod(shape))
    out = np.empty(n + 2 * _PAD)[_PAD:_PAD + n].reshape(shape)
    fn(*args, out=out)
    return out[()] if out.ndim == 0 else out


def arctan2(y, x):
    return _apart(np.arctan2, y, x)


def arccos(x):
    return _apart(np.arccos, x)


def arcsin(x):
    return _apart(np.arcsin, x)


def arctan(x):
    return _apart(np.arctan, x)


def exp(x):
    return _apart(np.exp, x)


def cbrt(x):
    return _apart(np.cbrt, x)
