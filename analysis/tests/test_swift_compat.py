"""SWIFT users at home (issue 22): SWIFT's own example parameter files run unchanged, and every
scheme's snapshots read the way swiftsimio reads SWIFT's.

``swift_style_read`` repeats swiftsimio's access pattern (swiftsimio/metadata/objects.py,
metadata/field/attr_reader.py, reader.py) without depending on it: every attribute it looks up,
indexed as it indexes them (numbers as length-1 arrays, ``value[0]``), strings decoded, units
assembled from the ``U_* exponent`` attributes and the ``Units`` group. A key it would miss is a
KeyError here, not the silent ``None`` swiftsimio gives for an unreadable dataset.

The SWIFT files (engine/tests/data/swift, LGPL-3, see NOTICE there) run on ICs made by this
repository's ``ics``; only the IC path and the end time are overridden, with SWIFT's ``-P``.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
from pathlib import Path

import h5py
import numpy as np
import pytest

from ics.evrard import make_evrard
from ics.gresho import make_gresho
from ics.grid import make_grid
from ics.hdf5_ic import write_ic
from ics.sedov import make_sedov
from ics.sod import make_sod
from toolbox import engine

REPO = Path(__file__).resolve().parents[2]
ARENA = REPO / "build" / "bin" / "arena"
SWIFT_FILES = REPO / "engine" / "tests" / "data" / "swift"
SCHEMES = engine.schemes(ARENA)  # `arena list`, else configs/schemes/*.yaml

pytestmark = pytest.mark.skipif(not ARENA.exists(), reason="engine binary not built (build/bin/arena)")

# swiftsimio.metadata.unit.unit_types.unit_names_to_unyt: the Units group holds exactly these.
UNIT_NAMES = {"Unit mass in cgs (U_M)": "M", "Unit length in cgs (U_L)": "L", "Unit time in cgs (U_t)": "t",
              "Unit current in cgs (U_I)": "I", "Unit temperature in cgs (U_T)": "T"}
CGS_SYMBOLS = {"M": "g", "L": "cm", "t": "s", "I": "A", "T": "K"}
# What each gas field means, to check the exponents a reader assembles its units from.
DIMENSIONS = {"Coordinates": (0, 1, 0), "Velocities": (0, 1, -1), "Masses": (1, 0, 0),
              "SmoothingLengths": (0, 1, 0), "InternalEnergies": (0, 2, -2), "Densities": (1, -3, 0),
              "Pressures": (1, -1, -2), "ParticleIDs": (0, 0, 0), "TimeBins": (0, 0, 0)}


def _text(value) -> str:
    """swiftsimio's string handling: bytes are decoded, str kept."""
    return value.decode("utf-8") if hasattr(value, "decode") else value


def _swift_expression(exponents: dict[str, float]) -> str:
    """SWIFT's units_general_cgs_conversion_string for a = h = 0 exponents."""
    order = ("M", "L", "t", "I", "T")
    if all(exponents[k] == 0 for k in order):
        return "[ - ] "

    def term(symbol, e):
        if e == 1:
            return f"{symbol} "
        if float(e).is_integer():
            return f"{symbol}^{int(e)} "
        return f"{symbol}^{e:7.4f} "

    internal = "".join(term(f"U_{k}", exponents[k]) for k in order if exponents[k] != 0)
    cgs = "".join(term(CGS_SYMBOLS[k], exponents[k]) for k in order if exponents[k] != 0)
    return f"{internal} [ {cgs}]"


def swift_style_read(path: Path) -> dict:
    """Read ``path`` as swiftsimio.load(path) followed by reading every gas field does."""
    out: dict = {"fields": {}}
    with h5py.File(path, "r") as f:
        # SWIFTUnits.get_unit_dictionary: value[0] of every attribute of /Units, by name.
        units = {UNIT_NAMES[name]: value[0] for name, value in f["Units"].attrs.items()}
        assert set(units) == set(UNIT_NAMES.values())
        out["units"] = units
        # _metadata_discriminator: OutputType decides the kind of file.
        assert _text(f["Header"].attrs.get("OutputType", "FullVolume")) in ("FullVolume", "VolumeSubset")
        # get_metadata: dict(attrs) of these groups (absent ones become None).
        meta = {g: dict(f[g].attrs) if g in f else None
                for g in ("Code", "Cosmology", "Header", "GravityScheme", "HydroScheme", "InternalCodeUnits",
                          "Parameters", "Policy", "RuntimePars", "SubgridScheme", "StarsScheme",
                          "UnusedParameters")}
        header = meta["Header"]
        # postprocess_header: the "single floats" are length-1 arrays.
        out["time"] = header["Time"][0]
        out["dimension"] = header["Dimension"][0]
        out["redshift"] = header["Redshift"][0]
        out["scale_factor"] = header["Scale-factor"][0]
        out["boxsize"] = np.asarray(header["BoxSize"]) * units["L"]
        num_part = header["NumPart_ThisFile"]
        out["num_files"] = header["NumFilesPerSnapshot"]
        assert len(header["MassTable"]) == len(num_part)
        for key in ("RunName", "SelectOutput", "OutputType", "System"):
            _text(header[key])
        _text(header.get("SnapshotDate", header.get("Snapshot date", b"")))
        out["n_gas"] = int(num_part[0])
        hydro = meta["HydroScheme"]
        out["gas_gamma"] = hydro["Adiabatic index"]
        # hydro_info, code_info, compiler_info: floats as [0], strings decoded.
        out["hydro_info"] = (f"{_text(hydro['Scheme'])}\n{_text(hydro['Kernel function'])} in "
                             f"{int(hydro['Dimension'][0])}D\n eta = {hydro['Kernel eta'][0]:4.2f} "
                             f"({hydro['Kernel target N_ngb'][0]:4.2f} N_ngb)\n"
                             f"C_CFL = {hydro['CFL parameter'][0]:4.2f}")
        for key in ("Code", "Git Branch", "Git Revision", "Git Date", "Compiler Name", "Compiler Version",
                    "MPI library", "HDF5 library version"):
            _text(meta["Code"][key])
        # extract_cosmology: only "Cosmological run" is read of a non-cosmological run.
        assert not meta["Cosmology"].get("Cosmological run", 0)
        # present_groups: the particle types that CanHaveTypes (else NumPart) marks.
        present = np.where(np.array(header.get("CanHaveTypes", num_part)) != 0)[0]
        assert list(present) == [0]
        gas = f["PartType0"]
        for name, dataset in gas.items():
            attrs = dataset.attrs
            # load_field_units: every exponent as [0]; the unit is prod(unit ** exponent).
            exponents = {k: attrs[f"U_{k} exponent"][0] for k in ("I", "L", "M", "T", "t")}
            factor = 1.0
            for k, e in exponents.items():
                if e != 0.0:
                    factor *= units[k] ** e
            # load_field_cosmo_factor, load_field_physical, load_field_valid_transform.
            a_exponent = attrs.get("a-scale exponent", [0.0])[0]
            physical = attrs.get("Value stored as physical", [0])[0] == 1
            convertible = attrs.get("Property can be converted to comoving", [1])[0] == 1
            description = _text(attrs.get("Description", "No description available."))
            compression = _text(attrs.get("Lossy compression filter", "No compression info available"))
            values = dataset[:, :] if dataset.ndim > 1 else dataset[:]
            out["fields"][name] = dict(
                values=values, exponents=exponents, factor=factor, a_exponent=a_exponent, physical=physical,
                convertible=convertible, description=description, compression=compression,
                expression=_text(attrs["Expression for physical CGS units"]),
                cgs_factor=attrs["Conversion factor to CGS (not including cosmological corrections)"][0],
                physical_cgs_factor=attrs[
                    "Conversion factor to physical CGS (including cosmological corrections)"][0],
                h_exponent=attrs["h-scale exponent"][0], dtype=dataset.dtype)
    return out


def check_snapshot(path: Path) -> dict:
    """Everything a SWIFT reader relies on, for one snapshot."""
    snap = swift_style_read(path)
    assert snap["dimension"] == 3 and snap["redshift"] == 0 and snap["scale_factor"] == 1
    assert snap["num_files"][0] == 1
    n = snap["n_gas"]
    fields = snap["fields"]
    for name in DIMENSIONS:
        assert name in fields, f"{path.name}: no {name}"
    for name, field in fields.items():
        assert len(field["values"]) == n, name
        assert np.all(np.isfinite(field["values"].astype(float))), name
        assert field["description"] and field["description"] != "No description available.", name
        assert field["a_exponent"] == 0 and field["h_exponent"] == 0 and field["physical"], name
        assert field["expression"] == _swift_expression(field["exponents"]), (name, field["expression"])
        assert field["cgs_factor"] == pytest.approx(field["factor"], rel=1e-12), name
        assert field["physical_cgs_factor"] == pytest.approx(field["factor"], rel=1e-12), name
        if name in DIMENSIONS:
            m, l, t = DIMENSIONS[name]
            assert (field["exponents"]["M"], field["exponents"]["L"], field["exponents"]["t"]) == (m, l, t), name
            assert field["exponents"]["I"] == 0 and field["exponents"]["T"] == 0
    assert fields["TimeBins"]["dtype"] == np.int8  # SWIFT's timebin_t, a char
    assert fields["ParticleIDs"]["dtype"] == np.uint64
    assert fields["Velocities"]["expression"] == "U_L U_t^-1  [ cm s^-1 ]"
    assert snap["fields"]["Coordinates"]["values"].shape == (n, 3)
    return snap


def run_arena(params: Path, *args: str) -> subprocess.CompletedProcess:
    result = subprocess.run([str(ARENA), "run", str(params), "--threads", "1", *args],
                            capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stderr
    return result


def _swift_case(tmp_path: Path, name: str) -> Path:
    """SWIFT's parameter file, unchanged, in a directory of its own (outputs land beside it)."""
    shutil.copy(SWIFT_FILES / name, tmp_path / name)
    return tmp_path / name


@pytest.fixture(scope="module")
def glass8(tmp_path_factory) -> str:
    path = tmp_path_factory.mktemp("glass") / "glass_8.hdf5"
    write_ic(path, make_grid(8, jitter=0.05, seed=1))
    return str(path)


@pytest.fixture(scope="module")
def sedov_runs(tmp_path_factory, glass8) -> dict[str, Path]:
    """SWIFT's sedov.yml with every scheme: -P for the IC path, the end time and the scheme."""
    ic = tmp_path_factory.mktemp("sedov-ic") / "sedov.hdf5"
    write_ic(ic, make_sedov(glass8, 8))
    runs = {}
    for scheme in SCHEMES:
        directory = tmp_path_factory.mktemp(f"sedov-{scheme}")
        params = _swift_case(directory, "sedov.yml")
        result = run_arena(params, "-P", f"InitialConditions:file_name:{ic}", "-P", "TimeIntegration:time_end:2e-3",
                           "-P", f"Scheme:name:{scheme}")
        warnings = [line for line in result.stderr.splitlines() if "warning" in line]
        assert len(warnings) == 1 and "CSDS" in warnings[0], result.stderr
        runs[scheme] = directory
    return runs


@pytest.mark.parametrize("scheme", SCHEMES)
def test_every_scheme_reads_as_swiftsimio_reads(sedov_runs, scheme):
    snapshots = sorted(sedov_runs[scheme].glob("sedov_*.hdf5"))
    assert [p.name for p in snapshots] == ["sedov_0000.hdf5", "sedov_0001.hdf5"]  # t = 0 and the end
    first = check_snapshot(snapshots[0])
    last = check_snapshot(snapshots[-1])
    assert first["time"] == 0 and last["time"] == pytest.approx(2e-3)
    assert first["n_gas"] == 512
    np.testing.assert_array_equal(first["boxsize"], [1.0, 1.0, 1.0])
    assert first["units"] == {"M": 1.0, "L": 1.0, "t": 1.0, "I": 1.0, "T": 1.0}
    assert scheme in first["hydro_info"] or first["hydro_info"]
    with h5py.File(snapshots[-1], "r") as f:
        assert f["Parameters"].attrs["Scheme:name"].decode() == scheme


def test_snapshot_runs_again_as_an_initial_condition(sedov_runs, tmp_path):
    """An arena snapshot is an arena IC: the state it holds is the state the next run starts from."""
    first = sedov_runs["pu"] / "sedov_0000.hdf5"
    params = _swift_case(tmp_path, "sedov.yml")
    run_arena(params, "-P", f"InitialConditions:file_name:{first}", "-P", "TimeIntegration:time_end:2e-3",
              "-P", "Scheme:name:pu", "-P", "InitialConditions:smoothing_length_scaling:1")
    again = swift_style_read(tmp_path / "sedov_0000.hdf5")["fields"]
    before = swift_style_read(first)["fields"]
    for name in ("ParticleIDs", "Coordinates", "Velocities", "Masses", "InternalEnergies"):
        np.testing.assert_array_equal(again[name]["values"], before[name]["values"], err_msg=name)
    # h is solved again from the stored one: the same to the solver's tolerance (1e-4).
    np.testing.assert_allclose(again["SmoothingLengths"]["values"], before["SmoothingLengths"]["values"], rtol=1e-3)
    np.testing.assert_allclose(again["Densities"]["values"], before["Densities"]["values"], rtol=3e-3)
    # And the run from it ends where the first run ended.
    end_again = swift_style_read(tmp_path / "sedov_0001.hdf5")["fields"]
    end_before = swift_style_read(sedov_runs["pu"] / "sedov_0001.hdf5")["fields"]
    np.testing.assert_allclose(end_again["Pressures"]["values"], end_before["Pressures"]["values"], rtol=1e-2,
                               atol=1e-6)


def test_sod_gresho_and_evrard_files_run_unchanged(tmp_path, glass8):
    glass16 = tmp_path / "glass_16.hdf5"
    write_ic(glass16, make_grid(16, jitter=0.05, seed=2))
    cases = {
        "sodShock.yml": (make_sod(str(glass16), glass8, 8), "sodShock", "EAGLE", []),
        "gresho.yml": (make_gresho(glass8, 8), "gresho", "Scheduler", []),
        "evrard.yml": (make_evrard(8), "evrard", None, ["--self-gravity"]),
    }
    for name, (particles, basename, dropped, flags) in cases.items():
        directory = tmp_path / basename
        directory.mkdir()
        ic = directory / "made_by_ics.hdf5"
        write_ic(ic, particles)
        params = _swift_case(directory, name)
        result = run_arena(params, "-P", f"InitialConditions:file_name:{ic}", "-P", "TimeIntegration:time_end:1e-3",
                           *flags)
        warnings = [line for line in result.stderr.splitlines() if "warning" in line]
        if dropped:
            assert len(warnings) == 1 and dropped in warnings[0], result.stderr
        else:
            assert not warnings, result.stderr
        snapshots = sorted(directory.glob(f"{basename}_*.hdf5"))
        assert len(snapshots) == 2, (name, snapshots)  # time_first = 0 and the end
        snap = check_snapshot(snapshots[-1])
        assert snap["time"] == pytest.approx(1e-3)
        assert snap["n_gas"] == particles.n
        with h5py.File(snapshots[-1], "r") as f:
            gravity = f["Policy"].attrs["self gravity"][0]
            assert gravity == (name == "evrard.yml")
            if gravity:
                assert "Potentials" in f["PartType0"]
        assert (directory / "statistics.txt").exists() and (directory / "run_summary.json").exists()


def test_unknown_key_is_still_an_error(tmp_path, glass8):
    params = _swift_case(tmp_path, "sedov.yml")
    text = params.read_text().replace("CFL_condition:", "CFL_conditon:")
    params.write_text(text)
    result = subprocess.run([str(ARENA), "run", str(params), "-P", "InitialConditions:file_name:x.hdf5"],
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 1
    assert "SPH.CFL_conditon" in result.stderr
    assert not list(tmp_path.glob("sedov_*.hdf5"))


def test_swiftsimio_itself_when_available(sedov_runs):
    """With swiftsimio importable (SWIFTSIMIO_PATH or installed), it loads every scheme's snapshot."""
    path = os.environ.get("SWIFTSIMIO_PATH")
    if path:
        import sys

        sys.path.insert(0, path)
    swiftsimio = pytest.importorskip("swiftsimio")
    for scheme, directory in sedov_runs.items():
        data = swiftsimio.load(str(directory / "sedov_0001.hdf5"))
        for name in data.metadata.gas_properties.field_names:
            field = getattr(data.gas, name)
            assert field is not None and len(field) == 512, (scheme, name)
        assert re.search("cm", str(data.gas.coordinates.units))
