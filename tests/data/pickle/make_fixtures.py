#!/usr/bin/python3
"""Writes the pickle and npz fixtures for troupe_io_tests with CPython's pickle and NumPy.

Run once with Debian's python3 + python3-numpy (`/usr/bin/python3 make_fixtures.py`); the outputs
are committed. Every array value follows a closed formula that tests/io/io_test_util.h restates (ramp),
so the C++ tests check the reader against the formula, not against itself. All values are exact
in binary floating point, so the tests compare with ==.
"""
import os
import pickle
import pickletools

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
NPZ_DIR = os.path.join(os.path.dirname(HERE), "npz")
PROTOCOLS = (2, 3, 4, 5)
# The command the malicious fixtures would run; the tests check this file never appears.
PWNED_MARKER = "/tmp/troupe_pickle_fixture_pwned"


def ramp(shape, dtype, scale, offset):
    """value[i] = (i % 61) * scale + offset over the C-order flat index i."""
    count = int(np.prod(shape))
    return ((np.arange(count) % 61) * scale + offset).astype(dtype).reshape(shape)


def aioz_motion():
    """A two-dancer, five-frame sequence shaped like AIOZ-GDance's motions_smpl/<seq>.pkl."""
    return {
        "smpl_poses": ramp((2, 5, 72), np.float32, 0.125, -3.0),
        "root_trans": ramp((2, 5, 3), np.float32, 0.5, -1.25),
        "smpl_betas": ramp((2, 10), np.float32, 0.0625, 0.0),
        "meta": {"orig_start": 829, "orig_end": 1650},
    }


def all_value_kinds():
    shared = [1, 2]
    return {
        "none": None,
        "true": True,
        "false": False,
        "small_int": 7,
        "neg_int": -300,
        "int32_max": 2**31 - 1,
        "big_neg_int": -(2**40) - 3,
        "int64_max": 2**63 - 1,
        "float": -2.5e-3,
        "str": "r-7Z1Tg_Sbw_04_829_1650",
        "unicode": "T\u00e4nzer \u266a \u821e",
        "long_str": "x" * 300,
        "bytes": bytes(range(256)),
        "empty_bytes": b"",
        "list": [1, "two", 3.0, None],
        "tuple": (1, "a", 2.5),
        "empty_tuple": (),
        "nested": {"a": {"b": [1, [2, [3]]]}},
        "other_keys": {1: "one", -2: "minus two", (3, "x"): "tuple key"},
        "shared": [shared, shared],
        "f32_c": ramp((2, 3, 4), np.float32, 0.5, -3.0),
        "f64_fortran": np.asfortranarray(ramp((3, 4), np.float64, 1.5, 0.25)),
        "f32_fortran3d": np.asfortranarray(ramp((2, 3, 4), np.float32, 0.25, 1.0)),
        "i64": np.array([-(2**40), 0, 2**40 + 1], dtype=np.int64),
        "i32": ramp((2, 3), np.int32, 1, -3),
        "i16": ramp((4,), np.int16, -7, 2),
        "i8": ramp((5,), np.int8, 2, -60),
        "u8": ramp((6,), np.uint8, 4, 3),
        "u16": ramp((3,), np.uint16, 1000, 1),
        "u32": ramp((3,), np.uint32, 70000, 5),
        "u64": ramp((3,), np.uint64, 2**33, 9),
        "bool": np.array([True, False, True]),
        "empty": np.zeros((0, 3), np.float32),
        "zero_d": np.array(3.25),
        "strided": ramp((4, 5), np.float64, 1.0, 0.0)[:, ::2],
        "np_f32": np.float32(1.5),
        "np_f64": np.float64(0.1),
        "np_i64": np.int64(-9),
        "np_bool": np.bool_(True),
    }


def write(path, data):
    with open(path, "wb") as f:
        f.write(data)


class RunsOnLoad:
    """Pickles as a call to `function(argument)`, the way a hostile pickle runs code."""

    def __init__(self, function, argument):
        self.function, self.argument = function, argument

    def __reduce__(self):
        return self.function, (self.argument,)


def write_pickles():
    for p in PROTOCOLS:
        write(os.path.join(HERE, f"aioz_motion_p{p}.pkl"), pickle.dumps(aioz_motion(), protocol=p))
        write(os.path.join(HERE, f"values_p{p}.pkl"), pickle.dumps(all_value_kinds(), protocol=p))
    # NumPy 2 pickles name numpy._core.*; protocol 2 spells globals as text lines, so renaming
    # the module keeps the pickle well-formed (NumPy 1.24 here cannot write it directly).
    renamed = pickle.dumps(aioz_motion(), protocol=2).replace(b"numpy.core.", b"numpy._core.")
    pickletools.dis(renamed, out=open(os.devnull, "w"))
    write(os.path.join(HERE, "aioz_motion_numpy2_names_p2.pkl"), renamed)
    # Never loaded here: the point is that Troupe refuses them.
    write(os.path.join(HERE, "evil_os_system_p0.pkl"),
          b"cos\nsystem\n(S'touch " + PWNED_MARKER.encode() + b"'\ntR.")
    write(os.path.join(HERE, "evil_builtins_eval_p4.pkl"),
          pickle.dumps(RunsOnLoad(eval, f"open('{PWNED_MARKER}', 'w')"), protocol=4))


def npz_members():
    return {
        "poses": ramp((2, 3, 4), np.float32, 0.125, -3.0),
        "trans": np.asfortranarray(ramp((3, 3), np.float64, 0.5, -1.25)),
        "counts": ramp((2, 2), np.int32, 3, -2),
        "flags": np.array([True, False, True]),
        "fps": 30,
        "up": "z",
        "title": "T\u00e4nzer \u266a",
    }


def write_npzs():
    os.makedirs(NPZ_DIR, exist_ok=True)
    np.savez(os.path.join(NPZ_DIR, "motion_savez.npz"), **npz_members())
    np.savez_compressed(os.path.join(NPZ_DIR, "motion_savez_compressed.npz"), **npz_members())


if __name__ == "__main__":
    write_pickles()
    write_npzs()
