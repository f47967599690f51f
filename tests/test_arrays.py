"""How (N, 2) arrays cross into the core."""

import numpy as np
import pytest

import stringnet as sn
from stringnet import _core


def test_float64_c_contiguous_is_not_copied():
    a = np.ascontiguousarray(np.arange(20.0).reshape(10, 2))
    assert _core._buffer_address(a) == a.ctypes.data
    view = a[2:6]  # a C-contiguous slice is still read in place
    assert _core._buffer_address(view) == view.ctypes.data


@pytest.mark.parametrize(
    "array_like",
    [[[1, 2], [3, 4]], np.array([[1, 2], [3, 4]], dtype=np.int32), np.asfortranarray([[1.0, 2.0], [3.0, 4.0]]),
     np.array([[1, 2], [3, 4]], dtype=np.float32), np.arange(8.0).reshape(4, 2)[::2]],
    ids=["list", "int32", "fortran", "float32", "strided"],
)
def test_other_real_array_likes_are_converted(array_like):
    expected = np.asarray(array_like, dtype=float)
    np.testing.assert_array_equal(sn.saturate(array_like, 1e9), expected)
    address = _core._buffer_address(array_like)
    assert address != 0
    if isinstance(array_like, np.ndarray):  # read through a converted copy, never the original's buffer
        assert address != array_like.ctypes.data


@pytest.mark.parametrize(
    "bad, message",
    [(np.zeros(2), r"got \(2,\)"), (np.zeros((3, 3)), r"got \(3, 3\)"), (np.zeros((1, 2, 2)), r"got \(1, 2, 2\)"),
     (np.zeros((2, 2), dtype=complex), "complex128"), (np.zeros((2, 2), dtype=bool), "bool"), ("ab", "dtype")],
)
def test_wrong_shapes_and_types_are_type_errors(bad, message):
    with pytest.raises(TypeError, match=message):
        sn.sig(bad, 0.5)


def test_empty_arrays_are_fine():
    assert sn.sig(np.zeros((0, 2)), 0.5).shape == (0, 2)


def test_phase_codes_are_the_indices_of_phase_names():
    import stringnet as sn

    assert [sn.PHASE_NAMES[int(p.value)] for p in sn.Phase.__members__.values()] == list(sn.Phase.__members__)
    assert "PHASE_NAMES" in sn.__all__ and "RATIO_NAMES" in sn.__all__
    assert "PHASE_NAMES" in sn.SimulationResult.__doc__ and "RATIO_NAMES" in sn.SimulationResult.__doc__
