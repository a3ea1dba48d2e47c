#!/usr/bin/env python3
"""Writes the seed corpus of fuzz_h5_file (tests/fuzz/corpus/h5_file/, no .h5 suffix so that
.gitignore keeps them): files in the layout of docs/hdf5.md as h5py writes them (what a user's
--init file looks like), and variants each reader must refuse with H5Error: wrong classes,
shapes and ranks, non-scalar string attributes, and datasets whose declared size is far beyond
the bytes in the file. libhdf5 is not instrumented, so these seeds are how the fuzzer reaches
those branches. Needs Debian's h5py: /usr/bin/python3 tests/fuzz/make_h5_seeds.py"""
import os

import h5py
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, "corpus", "h5_file")
N = 5
COLUMNS = ["strain", "time", "S", "P", "S_kin", "P_kin", "kinetic_energy", "z", "S_end", "z_nr",
           "relax_steps", "relax_steps_max", "residual_force"]


def fixed(s):
    return np.bytes_(s)  # fixed-length string, as shearjam writes them


def config(f, n=N, **over):
    g = f.create_group("config")
    g.attrs["N"] = np.int64(n)
    g.attrs["L"] = 4.25
    g.attrs["strain"] = 0.5
    g.attrs["time"] = 10.0
    rng = np.random.default_rng(1)
    rows = min(n, N)  # the attribute may claim more disks than the datasets hold
    data = {
        "position": rng.uniform(0, 4.2, (rows, 2)),
        "velocity": rng.normal(0, 1e-3, (rows, 2)),
        "omega": rng.normal(0, 1e-2, rows),
        "diameter": np.where(np.arange(rows) % 2 == 0, 1.0, 1.4),
        "contact_pair": np.array([[0, 1], [1, 4]], dtype=np.int64),
        "contact_ut": np.array([1e-3, -2e-3]),
    }
    data.update(over)
    for k, v in data.items():
        if v is not None:
            g.create_dataset(k, data=v, track_times=False)
    return g


def series(f, rows=3):
    g = f.create_group("series")
    g.attrs["rows"] = np.int64(rows)
    g.attrs["columns"] = fixed(",".join(COLUMNS))
    for i, c in enumerate(COLUMNS):
        g.create_dataset(c, data=np.linspace(0, 1, rows) + i, track_times=False)
    return g


def checkpoint(f, spec='{"phi":0.85}'):
    g = f.create_group("checkpoint")
    g.attrs["steps"] = np.int64(1000)
    g.attrs["strain_origin"] = 0.25
    g.attrs["engine_version"] = fixed("0.2.0")
    g.attrs["job_spec"] = spec
    return g


def write(name, fill):
    with h5py.File(os.path.join(OUT, name), "w", track_order=False) as f:
        fill(f)


def main():
    os.makedirs(OUT, exist_ok=True)
    write("init_h5py", lambda f: config(f))
    write("checkpoint_ok", lambda f: (config(f), series(f), checkpoint(f, fixed('{"phi":0.85}'))))
    write("checkpoint_vlen_spec", lambda f: (config(f), series(f), checkpoint(f)))

    def result(f):
        config(f)
        series(f)
        r = f.create_group("result")
        for k in ["S", "P", "z"]:
            r.attrs[k] = 1.0
            r.attrs[k + "_err"] = 0.1
        r.attrs["job_spec"] = fixed('{"phi":0.85}')
    write("result_ok", result)

    # Refusals the readers must make, each one file.
    write("n_float", lambda f: config(f).attrs.__setitem__("N", 5.0))
    write("n_huge", lambda f: config(f).attrs.__setitem__("N", np.int64(2**62)))
    write("position_rank3", lambda f: config(f, position=np.zeros((N, 2, 1))))
    write("position_int", lambda f: config(f, position=np.zeros((N, 2), dtype=np.int32)))
    write("contact_pair_float", lambda f: config(f, contact_pair=np.zeros((2, 2))))
    write("contact_pair_wide", lambda f: config(f, contact_pair=np.zeros((2, 3), dtype=np.int64)))

    def string_array_spec(f):
        config(f)
        series(f)
        g = checkpoint(f)
        del g.attrs["job_spec"]
        g.attrs.create("job_spec", np.array([b"{}", b"{}", b"{}", b"{}"], dtype="S64"))
    write("spec_fixed_string_array", string_array_spec)

    def vlen_array_spec(f):
        config(f)
        series(f)
        g = checkpoint(f)
        del g.attrs["job_spec"]
        g.attrs["job_spec"] = ["{}", "{}", "{}", "{}"]
    write("spec_vlen_string_array", vlen_array_spec)

    def steps_array(f):
        config(f)
        series(f)
        g = checkpoint(f)
        g.attrs["steps"] = np.array([1, 2], dtype=np.int64)
    write("steps_array", steps_array)

    def huge_dataset(f):
        # Declared (2**40, 2), never written: libhdf5 serves fill values for all of it.
        g = config(f, n=2**40, position=None)
        g.create_dataset("position", shape=(2**40, 2), maxshape=(None, 2), chunks=(1024, 2),
                         dtype="f8", track_times=False)
    write("position_huge_unwritten", huge_dataset)

    def overflow_dataset(f):
        # Element count 2**33 * 2**31 * 2 wraps to 0 in 64 bits.
        g = config(f, n=2**33, position=None)
        g.create_dataset("position", shape=(2**33, 2**31), maxshape=(None, None),
                         chunks=(1, 1024), dtype="f8", track_times=False)
    write("position_count_overflow", overflow_dataset)

    def huge_series(f):
        config(f)
        g = f.create_group("series")
        for c in COLUMNS:
            g.create_dataset(c, shape=(2**36,), maxshape=(None,), chunks=(4096,), dtype="f8",
                             track_times=False)
    write("series_huge_unwritten", huge_series)

    def huge_chunk(f):
        # Five disks, but chunks of 2**26 rows (1 GiB): libhdf5 reads a chunk whole.
        g = config(f, position=None)
        g.create_dataset("position", shape=(N, 2), maxshape=(None, 2), chunks=(2**26, 2),
                         dtype="f8", track_times=False)
    write("position_huge_chunk", huge_chunk)

    # config_huge_number_type, config_header_asks_8gib, config_local_heap_loops and
    # checkpoint_wild_heap_reference are not made here: they are the fuzzer's own mutations of
    # seeds (a float type of about 400 MB an element; an object header that declares 8 GiB; a
    # local heap free list that loops; a vlen string pointing at a wild global-heap address), kept
    # byte for byte as fuzz_h5_file found them (tests/fuzz/README.md).


if __name__ == "__main__":
    main()
