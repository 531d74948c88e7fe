"""flockpipe.calibration.inputs: calibration tables read into the numbers the models take."""

import numpy as np
import pandas as pd
import pytest

from flockpipe.calibration.inputs import (
    TABLES,
    job_tables,
    lattice_row,
    model_call,
    model_inputs,
    recorded_chain_probabilities,
    simulate_kwargs,
    solved_spacing,
    split_inputs,
)
from flockpipe.calibration.motor import KIND as MOTOR
from flockpipe.calibration.neighbourhood import lattice_spacing
from flockpipe.calibration.sysid import GAMMA_NAMES
from flockpipe.io import SCHEMAS, ArtifactError, write_table
from flockpipe.provenance import ProvenanceError
from flockpipe.scenario import Scenario

SCEN = Scenario()


def gamma_table():
    row = dict(zip(GAMMA_NAMES, [0.9, 0.8, 0.7, 0.6], strict=True))
    return pd.DataFrame([{**row, "speed": 0.12}])


def test_gamma_table_gives_gamma_and_speed(tmp_path):
    """From a DataFrame, and from a Parquet path read as a gamma table."""
    fit = {"loss": 0.0, "calls": 1, "converged": True, "init": "paper", "md_mode": "mean"}
    path = write_table(gamma_table().assign(**fit, message=""), tmp_path / "g.parquet", "gamma")
    for table in (gamma_table(), path):
        got = model_inputs(SCEN, 10, gamma=table)
        assert set(got) == {"gamma", "speed"}
        np.testing.assert_array_equal(got["gamma"], [0.9, 0.8, 0.7, 0.6])
        assert got["speed"] == 0.12


def test_lattice_row_of_n_and_a_missing_n():
    lat = pd.DataFrame({"n": [4, 10], "n_ngb": [3, 9], "d": [0.55, 0.61], "residual": [0.0, 0.0]})
    assert lattice_row(lat, 10) == (0.61, 9)
    assert model_inputs(SCEN, 4, lattice=lat) == {"spacing": (0.55, 3)}
    with pytest.raises(ValueError, match="^the lattice table has no row for N = 20$"):
        lattice_row(lat, 20)


def test_lattice_row_reads_a_lattice_artifact_and_refuses_another_kind(tmp_path):
    """A path is read as a ``lattice`` table: its row of N, and a file written as another kind
    (with lattice columns) is refused by its recorded kind."""
    lat = pd.DataFrame({"n": [4, 10], "n_ngb": [3, 9], "d": [0.55, 0.61], "residual": [0.0, 0.0]})
    path = write_table(lat, tmp_path / "lattice.parquet", "lattice")
    assert lattice_row(path, 10) == (0.61, 9)
    assert model_inputs(SCEN, 4, lattice=str(path)) == {"spacing": (0.55, 3)}
    gmm_columns = {c: 0 for c in SCHEMAS["gmm"] if c not in lat} | {"traj": "eight"}
    other = write_table(lat.assign(**gmm_columns), tmp_path / "gmm.parquet", "gmm")
    with pytest.raises(ArtifactError, match="is a 'gmm' table, expected 'lattice'"):
        lattice_row(other, 4)


def test_solved_spacing_is_the_fixed_point_of_eqs_18_to_21():
    d, n_ngb, _ = lattice_spacing(10, SCEN.controller.D, SCEN.sensing.range, 0.4)
    assert solved_spacing(SCEN, 10, d0=0.4) == (d, n_ngb)
    # the default start is d0 = 0.5 m (Nelder-Mead's last digits depend on where it starts)
    assert solved_spacing(SCEN, 10) == solved_spacing(SCEN, 10, d0=0.5)
    assert solved_spacing(SCEN, 10, d0=0.5) != solved_spacing(SCEN, 10, d0=1.5)


def test_recorded_probabilities_fill_an_unvisited_zone(tmp_path):
    rows = [
        {"traj": "eight", "n": 4, "n_ngb": 3, "source": s, "target": t, "count": 0, "total": 0,
         "p": {"R-F": np.nan, "F-R": 0.1, "F-A": 0.2, "A-F": 0.3}.get(f"{s}-{t}", 0.0),
         "occupancy": 1.0, "speed": 0.1}
        for s in "RFA" for t in "RFA"
    ]  # fmt: skip
    path = write_table(pd.DataFrame(rows), tmp_path / "t.parquet", "transitions")
    np.testing.assert_array_equal(
        recorded_chain_probabilities(path, 4, "eight"), [0.5, 0.1, 0.2, 0.3]
    )
    np.testing.assert_array_equal(
        model_inputs(SCEN, 4, transitions=str(path))["p"], [0.5, 0.1, 0.2, 0.3]
    )


def test_unknown_table_and_none_left_out():
    assert model_inputs(SCEN, 4, gmm=None, lattice=None) == {}
    with pytest.raises(ValueError, match=r"^unknown calibration table motor; choose from \("):
        model_inputs(SCEN, 4, motor="m.parquet")
    with pytest.raises(ValueError, match=r"^unknown calibration table motor, pdf; choose from"):
        model_inputs(SCEN, 4, pdf="p.parquet", motor="m.parquet")


def test_split_keeps_numbers_as_options():
    options, tables = split_inputs(
        {"transitions": "t.parquet", "gamma": [0.5] * 4, "speed": 0.2, "init": "area"}
    )
    assert tables == {"transitions": "t.parquet"}
    assert options == {"gamma": [0.5] * 4, "speed": 0.2, "init": "area"}
    assert TABLES == ("transitions", "gamma", "gmm", "lattice")


def test_simulate_kwargs_solve_the_lattice_spacing_only_where_none_is_given():
    """uM-R (lattice) without a lattice table or a spacing gets d(N) solved from d0 (default
    0.5 m, not passed on); a table's row or a spacing option is used as given. d0 is no option
    that another model's keywords lose."""
    lat = pd.DataFrame({"n": [10], "n_ngb": [9], "d": [0.61], "residual": [0.0]})
    assert simulate_kwargs("mmr-lattice", SCEN, 10, {}, {}) == {
        "spacing": solved_spacing(SCEN, 10, 0.5)
    }
    assert simulate_kwargs("mmr-lattice", SCEN, 10, {"d0": 0.4, "init": "area"}, {}) == {
        "spacing": solved_spacing(SCEN, 10, 0.4),
        "init": "area",
    }
    assert simulate_kwargs("mmr-lattice", SCEN, 10, {}, {"lattice": lat}) == {"spacing": (0.61, 9)}
    given = {"spacing": (0.7, 5)}
    assert simulate_kwargs("mmr-lattice", SCEN, 10, given, {}) == given
    assert simulate_kwargs("mmc-recorded", SCEN, 10, {"d0": 0.4}, {}) == {"d0": 0.4}


def test_simulate_kwargs_options_win_over_a_tables_number():
    got = simulate_kwargs("mmc-geometric", SCEN, 10, {"speed": 0.3}, {"gamma": gamma_table()})
    assert got["speed"] == 0.3
    np.testing.assert_array_equal(got["gamma"], [0.9, 0.8, 0.7, 0.6])


def motor_frame(gain: float) -> pd.DataFrame:
    return pd.DataFrame(
        {
            "parameter": ["motor_gain", "range_noise", "bearing_noise"],
            "value": [gain, 0.05, 0.2],
            "stderr": 0.0,
            "n_samples": 1,
        }
    )


def test_model_call_applies_the_motor_table_to_the_models_that_take_it(tmp_path):
    """The scenario of uM-A and uM-R carries the motor table's values (a path is recorded in
    the metadata, a DataFrame is not); the other models are refused one."""
    path = write_table(motor_frame(0.7), tmp_path / "m.parquet", MOTOR, params=SCEN.flat_params())
    for name in ("mma", "mma-nokin", "mmr-gmm"):
        call = model_call(name, SCEN, 4, motor=str(path))
        assert call.scenario.motor_gain == 0.7 and call.scenario.sensing.range_noise == 0.05
        assert call.metadata == {"motor_calibration": str(path)}
    framed = model_call("mmr-lattice", SCEN, 10, motor=motor_frame(0.9))
    assert framed.scenario.motor_gain == 0.9 and framed.metadata == {}
    plain = model_call("mma", SCEN, 4)
    assert plain.scenario is SCEN and plain.metadata == {} and plain.kwargs == {}
    with pytest.raises(ValueError, match="^model 'submicro' takes no motor table; mma, "):
        model_call("submicro", SCEN, 4, motor=str(path))


def test_model_call_refuses_a_table_its_record_does_not_read_or_made_elsewhere(tmp_path):
    with pytest.raises(ValueError, match="^model 'mmc-recorded' takes no gamma table; it reads "):
        model_call("mmc-recorded", SCEN, 10, tables={"gamma": gamma_table()})
    with pytest.raises(ValueError, match="^model 'mma' takes no gmm table$"):
        model_call("mma", SCEN, 4, tables={"gmm": "gmm.parquet"})
    lat = pd.DataFrame({"n": [10], "n_ngb": [9], "d": [0.61], "residual": [0.0]})
    other = Scenario().with_(D=0.7).flat_params()
    path = write_table(lat, tmp_path / "lattice.parquet", "lattice", params=other)
    with pytest.raises(ProvenanceError, match="was made with controller.D = 0.7, but out.parquet"):
        model_call("mmr-lattice", SCEN, 10, tables={"lattice": str(path)}, consumer="out.parquet")


def test_model_call_gives_the_numbers_and_options_of_simulate_kwargs():
    call = model_call(
        "mmc-geometric", SCEN, 10, options={"init": "area"}, tables={"gamma": gamma_table()}
    )
    want = simulate_kwargs("mmc-geometric", SCEN, 10, {"init": "area"}, {"gamma": gamma_table()})
    assert call.kwargs.keys() == want.keys() and call.kwargs["init"] == "area"
    np.testing.assert_array_equal(call.kwargs["gamma"], want["gamma"])
    assert call.stages.setup.keywords == {"source": "geometric"}


def test_job_tables_are_the_inputs_named_as_tables():
    inputs = {"gmm": "results/calibration/gmm.parquet", "calibration": "motor.parquet", "pdf": "x"}
    assert job_tables(inputs) == {"gmm": "results/calibration/gmm.parquet"}
    assert job_tables({"lattice": []}) == {}
