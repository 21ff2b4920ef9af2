"""Whether two snapshots hold the same particle data, bit for bit (a pure reorganisation of the
engine must give that); else each dataset's largest relative difference. Particles are matched by
their ids, so the two runs may store them in different orders.
    /usr/bin/python3 bench/same_snapshots.py A.hdf5 B.hdf5
"""
import sys

import h5py
import numpy as np


def datasets(f):
    out = {}
    f.visititems(lambda name, obj: out.__setitem__(name, obj[()]) if isinstance(obj, h5py.Dataset) else None)
    return out


def main(a_path, b_path):
    with h5py.File(a_path, "r") as fa, h5py.File(b_path, "r") as fb:
        a, b = datasets(fa), datasets(fb)
    ids = [k for k in a if k.lower().endswith("particleids")]
    oa = np.argsort(a[ids[0]]) if ids else None
    ob = np.argsort(b[ids[0]]) if ids else None
    same = True
    for name in sorted(set(a) | set(b)):
        if name not in a or name not in b:
            print(f"{name}: only in one file"); same = False; continue
        x, y = np.asarray(a[name]), np.asarray(b[name])
        if oa is not None and x.shape[:1] == oa.shape and y.shape[:1] == ob.shape:
            x, y = x[oa], y[ob]
        if x.shape != y.shape:
            print(f"{name}: shapes {x.shape} / {y.shape}"); same = False; continue
        if np.array_equal(x, y):
            continue
        same = False
        if np.issubdtype(x.dtype, np.floating):
            scale = np.maximum(np.abs(x), np.abs(y)).max() or 1.0
            print(f"{name}: max |diff| / max |value| = {np.abs(x - y).max() / scale:.3e}")
        else:
            print(f"{name}: differs")
    print("bit-identical" if same else "DIFFERENT")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:3]))
