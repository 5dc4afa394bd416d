"""Runs a case through lbrmt's C ABI with ctypes and numpy, reads its velocity both as
a copy and as a borrowed (zero-copy) view, and checks it against the Rust API's run of
the same case (examples/abi_reference.rs) bit for bit.

Usage: python run_case.py LIBRARY CASE.toml STEPS REFERENCE_LINE
(.ci/run passes the release cdylib and the line abi_reference printed.)"""
import ctypes
import sys

import numpy as np

LBRMT_OK = 0


def main():
    library, case_path, steps, reference = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4]
    lib = ctypes.CDLL(library)
    lib.lbrmt_create.restype = ctypes.c_void_p
    lib.lbrmt_create.argtypes = [ctypes.c_char_p, ctypes.c_char_p, ctypes.c_size_t]
    lib.lbrmt_destroy.argtypes = [ctypes.c_void_p]
    lib.lbrmt_step.argtypes = [ctypes.c_void_p, ctypes.c_uint64, ctypes.c_char_p, ctypes.c_size_t]
    lib.lbrmt_dims.argtypes = [ctypes.c_void_p] + [ctypes.c_void_p] * 3
    lib.lbrmt_copy_field.argtypes = [ctypes.c_void_p, ctypes.c_char_p, ctypes.c_void_p,
                                     ctypes.c_size_t, ctypes.c_char_p, ctypes.c_size_t]
    lib.lbrmt_borrow_field.argtypes = [ctypes.c_void_p, ctypes.c_char_p] + [ctypes.c_void_p] * 3 + [
        ctypes.c_char_p, ctypes.c_size_t]

    error = ctypes.create_string_buffer(512)
    with open(case_path, "rb") as f:
        sim = lib.lbrmt_create(f.read(), error, len(error))
    if not sim:
        sys.exit(f"lbrmt_create: {error.value.decode()}")
    try:
        if lib.lbrmt_step(sim, steps, error, len(error)) != LBRMT_OK:
            sys.exit(f"lbrmt_step: {error.value.decode()}")
        nx, ny, done = ctypes.c_size_t(), ctypes.c_size_t(), ctypes.c_uint64()
        lib.lbrmt_dims(sim, ctypes.byref(nx), ctypes.byref(ny), ctypes.byref(done))
        ux = np.empty((ny.value, nx.value), dtype=np.float64)
        code = lib.lbrmt_copy_field(sim, b"velocity_x", ux.ctypes.data, ux.size, error, len(error))
        if code != LBRMT_OK:
            sys.exit(f"lbrmt_copy_field: {error.value.decode()}")
        # The borrowed view: node (i, j) at data[first + j * stride + i], no copy.
        data, first, stride = ctypes.POINTER(ctypes.c_double)(), ctypes.c_size_t(), ctypes.c_size_t()
        code = lib.lbrmt_borrow_field(sim, b"velocity_x", ctypes.byref(data), ctypes.byref(first),
                                      ctypes.byref(stride), error, len(error))
        if code != LBRMT_OK:
            sys.exit(f"lbrmt_borrow_field: {error.value.decode()}")
        whole = np.ctypeslib.as_array(data, shape=(first.value + ny.value * stride.value,))
        view = np.lib.stride_tricks.as_strided(
            whole[first.value:], shape=(ny.value, nx.value), strides=(8 * stride.value, 8))
        if not np.array_equal(view.view(np.uint64), ux.view(np.uint64)):
            sys.exit("the borrowed velocity differs from the copy")
        # A bad field name is an error code with a message, not a crash.
        if lib.lbrmt_copy_field(sim, b"no_such_field", ux.ctypes.data, ux.size, error, len(error)) != 4:
            sys.exit("an unknown field name was not refused")
        digest = 0xCBF29CE484222325
        for b in ux.tobytes():
            digest = ((digest ^ b) * 0x100000001B3) & 0xFFFFFFFFFFFFFFFF
        expected = dict(zip(reference.split()[0::2], reference.split()[1::2]))
        got = f"{digest:016x}"
        if got != expected["velocity_x"] or str(done.value) != expected["steps"]:
            sys.exit(f"python: steps {done.value} velocity_x {got}; rust: {reference}")
        print(f"Python (ctypes + numpy): {nx.value} x {ny.value}, step {done.value}, "
              f"velocity_x {got} equals the Rust run; max |u_x| {np.abs(ux).max():.6e}")
    finally:
        lib.lbrmt_destroy(sim)


if __name__ == "__main__":
    main()
