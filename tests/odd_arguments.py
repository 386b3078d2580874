"""Odd argument values and the check that a public callable meets each one with the library's
typed error (or an answer) and nothing else: no raw NumPy/Python exception, no warning (a
ComplexWarning is a silently dropped imaginary part, an overflow a wrong number), no hang."""

import signal
import warnings

import numpy as np
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from kinematics import ArmangleError

#: Seconds one call may take before it counts as a hang.
HANG_SECONDS = 60


def odd_values(pose, poses):
    """Values no argument of armangle takes as they are (or takes and must check): wrong types,
    shapes and dtypes, NaN and infinities, numbers beyond float range, ragged lists; ``pose``
    (4, 4) and ``poses`` (2, 4, 4) are valid poses, odd where a number or a joint vector is
    meant; one object array holds ``range(10**9)`` (found by the deep profile, seed 20261256:
    converting it took over a minute)."""
    huge = np.empty(2, dtype=object)
    huge[:] = [range(10**9), 1.0]  # (a sequence inside an object array: expanding it would take minutes)
    return [huge, None, True, 1, -1, 0, 1.5, -1e-300, np.nan, np.inf, -np.inf, 1e308, 2**70, 10**400, 1j, "x", b"x", {}, object(),
            (1, 2), [], [[]], [1, [2]], np.zeros(0), np.zeros((0, 7)), np.array(1.0), np.float32(0.5), np.int64(3),
            np.zeros(7, dtype=complex), np.array(["a"] * 7), np.zeros(7, dtype=object), np.full(7, np.nan), np.zeros((2, 7)),
            np.zeros(6), np.zeros((3, 3)), np.full(3, 1e308), np.eye(4), np.full((4, 4), np.nan), pose, poses]


def junk():
    """A hypothesis strategy of odd values: the scalars and containers above, drawn at random,
    and arrays of any dtype and small shape."""
    scalars = st.one_of(st.none(), st.booleans(), st.integers(), st.floats(), st.complex_numbers(), st.text(max_size=5),
                        st.binary(max_size=5))
    arrays = hnp.arrays(st.sampled_from(["f8", "f4", "i8", "u1", "b1", "c16", "U2", "O"]),
                        hnp.array_shapes(min_dims=0, max_dims=3, max_side=8), elements=None, fill=st.nothing())
    return st.one_of(scalars, arrays, st.lists(scalars, max_size=8), st.lists(st.lists(st.floats(), max_size=4), max_size=4))


def _alarm(*_):
    raise TimeoutError


def outcome(fn, args, kwargs, nan_ok=False) -> str:
    """"" if ``fn(*args, **kwargs)`` returns or raises an :class:`ArmangleError`; else what it
    did instead. ``nan_ok``: an elementwise function whose NaN for a non-finite entry comes
    with NumPy's RuntimeWarning (as ``np.sin(np.inf)`` does)."""
    previous = signal.signal(signal.SIGALRM, _alarm)
    signal.alarm(HANG_SECONDS)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            warnings.filterwarnings("ignore", category=DeprecationWarning)  # (third-party imports: meshcat's pyzmq)
            if nan_ok:
                warnings.filterwarnings("ignore", category=RuntimeWarning, message="invalid value")
            fn(*args, **kwargs)
    except ArmangleError:
        pass
    except TimeoutError:
        return f"no answer within {HANG_SECONDS} s"
    except BaseException as exc:  # noqa: BLE001  (anything else is the failure this reports)
        return f"{type(exc).__name__}: {str(exc)[:120]}"
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)
    return ""


def slots(args, kwargs) -> list:
    """The arguments of a call: positional ones by index, keywords by name."""
    return list(range(len(args))) + list(kwargs)


def one_replaced(fn, args, kwargs, slot, value, nan_ok=False) -> str:
    """:func:`outcome` of the call with argument ``slot`` (an index or a name) set to ``value``."""
    a, k = list(args), dict(kwargs)
    if isinstance(slot, int):
        a[slot] = value
    else:
        k[slot] = value
    return outcome(fn, a, k, nan_ok)


def failures(fn, args, kwargs, values, nan_ok=False) -> list:
    """Every (argument, value, what happened) where one argument of ``fn(*args, **kwargs)``
    replaced by one of ``values`` did not give an answer or a typed error."""
    found = []
    for slot in slots(args, kwargs):
        for v in values:
            what = one_replaced(fn, args, kwargs, slot, v, nan_ok)
            if what:
                found.append((slot, _short(v), what))
    return found


def _short(v) -> str:
    """A short description of value v."""
    text = repr(v).replace("\n", " ")
    return f"{type(v).__name__}{getattr(v, 'shape', '')} {text[:40]}"
