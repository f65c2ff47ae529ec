"""The modes file (out/modes/*.npz): round trip and refusal of damaged files."""

import numpy as np
import pytest

from rom import read_modes, write_modes

from .synthetic import casing_modes


def test_round_trip(tmp_path):
    modes = casing_modes()
    path = tmp_path / "casing.npz"
    write_modes(path, modes)
    back = read_modes(path)
    assert np.array_equal(back.pair, modes.pair)
    assert (back.radial_op != modes.radial_op).nnz == 0
    assert back.info == modes.info
    assert back.frequency(4) == modes.frequency(4)


@pytest.mark.parametrize("content", [b"junk", b""])
def test_damaged_file_is_refused_naming_it(tmp_path, content):
    path = tmp_path / "casing.npz"
    path.write_bytes(content)
    with pytest.raises(ValueError) as info:
        read_modes(path)
    assert str(info.value).startswith(f"{path}: ")


def test_wrong_version_and_bad_shapes_are_refused(tmp_path):
    path = tmp_path / "casing.npz"
    write_modes(path, casing_modes())
    with np.load(path) as z:
        data = dict(z)
    np.savez(path, **{**data, "format_version": np.array(99)})
    with pytest.raises(ValueError, match="format_version 99, expected 1"):
        read_modes(path)
    np.savez(path, **{**data, "pair": data["pair"][:-1]})
    with pytest.raises(ValueError, match=f"^{path}: StructureModes"):
        read_modes(path)
