"""The one model registry: its records are consistent, and the lists that derive from it agree."""

import inspect

import pytest

from flockpipe import paper_numbers, registry
from flockpipe.analysis import costmap, speedups, stats
from flockpipe.analysis.figures import common
from flockpipe.calibration.inputs import TABLE_KEYWORDS
from flockpipe.design import study
from flockpipe.models import absolute, canonical, relative, submicro
from flockpipe.models.loader import model_function, model_stages
from flockpipe.registry import MODELS, STAGES


def test_names_on_disk_are_the_keys_and_unique_labels():
    assert all(name == m.name for name, m in MODELS.items())
    assert list(MODELS) == [
        "mma", "mma-nokin", "submicro", "submicro-kin", "mmc-recorded", "mmc-geometric",
        "meanfield", "mmr-gmm", "mmr-lattice",
    ]  # fmt: skip
    labels = [m.label for m in MODELS.values()]
    assert len(set(labels)) == len(labels)


def test_every_reference_is_a_model_of_a_level_at_least_as_rich():
    for m in MODELS.values():
        if m.reference is None:
            assert m.name == "submicro"  # the ground truth
            continue
        ref = MODELS[m.reference]
        assert ref.level <= m.level and ref.name != m.name


def test_spatial_models_are_the_two_richest_levels():
    assert registry.SPATIAL == {"submicro", "submicro-kin", "mma", "mma-nokin"}
    assert all(m.spatial == (m.level <= 1) for m in MODELS.values())


def test_stages_and_main_models():
    assert registry.stage_models("mma") == ["mma", "mma-nokin"]
    assert registry.stage_models("submicro") == ["submicro", "submicro-kin"]
    assert registry.stage_models("mmc") == ["mmc-recorded", "mmc-geometric", "meanfield"]
    assert registry.stage_models("mmr") == ["mmr-gmm", "mmr-lattice"]
    assert sorted(n for s in STAGES for n in registry.stage_models(s)) == sorted(MODELS)
    with pytest.raises(ValueError, match="^unknown stage 'macro'; choose from "):
        registry.stage_models("macro")
    # one per level, richest first
    assert registry.main_models() == ["submicro", "mma", "mmr-gmm", "mmc-recorded", "meanfield"]


def test_each_module_names_its_variants_from_the_registry():
    assert absolute.MODEL_NAMES == {True: "mma", False: "mma-nokin"}
    assert submicro.MODES == {"full": "submicro", "kin": "submicro-kin"}
    assert canonical.MODEL_NAMES == {"recorded": "mmc-recorded", "geometric": "mmc-geometric"}
    assert relative.MODEL_NAMES == {"gmm": "mmr-gmm", "lattice": "mmr-lattice"}


def test_model_function_and_stages_bind_the_options_of_the_record():
    for name, m in MODELS.items():
        fn = model_function(name)
        assert fn.keywords == dict(m.options)
        assert f"{fn.func.__module__}:{fn.func.__name__}" == m.target
        stages = model_stages(name)
        assert stages.setup.keywords == dict(m.options)
        assert stages.setup.func.__module__ == stages.run.__module__ == m.module
        assert set(m.options) <= set(inspect.signature(stages.setup.func).parameters)
    with pytest.raises(KeyError, match="unknown model 'mmx'"):
        model_function("mmx")
    with pytest.raises(KeyError, match="unknown model 'mmx'"):
        model_stages("mmx")


def test_labels_including_the_uncalibrated_run():
    assert registry.label("mma-nokin") == "µM-A (no kin)"
    assert registry.label("mma-uncal") == "µM-A (uncalibrated)"
    assert registry.label("other") == "other"


def test_derived_tables_of_the_library():
    assert stats.REFERENCES == {
        "submicro-kin": "submicro", "mma": "submicro", "mma-nokin": "submicro",
        "mmc-recorded": "mma", "mmc-geometric": "mma", "meanfield": "mma",
        "mmr-gmm": "mma", "mmr-lattice": "mma",
    }  # fmt: skip
    assert list(stats.REFERENCES) == list(registry.references())  # the order of model_errors
    # the paper's Table 3 columns, as the registry's models: its uM-R is GMM, its uM-C recorded
    table3 = paper_numbers.TABLE3.values
    assert speedups.PAPER_SPEEDUPS == {
        "submicro": table3["Sub-µM"],
        "submicro-kin": table3["Sub-µM (kin)"],
        "mma": table3["µM-A"],
        "mmr-gmm": table3["µM-R"],
        "mmc-recorded": table3["µM-C"],
    }
    colours = [m.colour for m in MODELS.values()]
    assert len(set(colours)) == len(colours) and all(0 <= c < 10 for c in colours)
    assert common.registry is registry


def test_records_cannot_be_edited_in_place():
    with pytest.raises(TypeError):
        MODELS["mma"].options["kinematics"] = False
    with pytest.raises(TypeError):
        MODELS["new"] = MODELS["mma"]


def test_each_record_names_the_tables_it_reads_and_whether_it_takes_the_motor_table():
    """The tables are calibration tables whose number the model's setup takes; the motor
    table goes to the models whose robots drive through uM-A's motor coefficient."""
    reads = {name: m.tables for name, m in MODELS.items() if m.tables}
    assert reads == {
        "mmc-recorded": ("transitions",), "mmc-geometric": ("gamma",),
        "meanfield": ("transitions",), "mmr-gmm": ("gmm",), "mmr-lattice": ("lattice",),
    }  # fmt: skip
    for name, tables in reads.items():
        takes = inspect.signature(model_stages(name).setup.func).parameters
        open_ended = any(p.kind is inspect.Parameter.VAR_KEYWORD for p in takes.values())
        assert open_ended or all(TABLE_KEYWORDS[t] in takes for t in tables), name
    assert registry.MOTOR_MODELS == ("mma", "mma-nokin", "mmr-gmm", "mmr-lattice")
    assert all(MODELS[m].stage in ("mma", "mmr") for m in registry.MOTOR_MODELS)


def test_the_ground_truth_is_the_one_model_without_a_reference():
    assert registry.GROUND_TRUTH == "submicro"
    assert costmap.GROUND_TRUTH is study.GROUND_TRUTH is registry.GROUND_TRUTH


def test_a_later_variant_never_renames_the_runs_of_an_earlier_one(monkeypatch):
    """A record sharing a module option's value with an earlier one (a uM-A with the cell
    list, kinematics on) leaves the earlier model's name for that value."""
    extra = registry._model(
        "mma-cells", "µM-A (cells)", MODELS["mma"].target, {"kinematics": True, "neighbours":
        "cells"}, "mma", "submicro", 1, False, 4, motor=True,
    )  # fmt: skip
    monkeypatch.setattr(registry, "MODELS", {**MODELS, "mma-cells": extra})
    assert registry.names_by_option(absolute.__name__, "kinematics") == {
        True: "mma",
        False: "mma-nokin",
    }
    assert registry.stage_models("mma") == ["mma", "mma-nokin", "mma-cells"]
