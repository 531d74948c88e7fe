"""sub-uM, calibrated uM-A and uM-A with coefficient 1, eq. 5 side by side."""

from flockpipe.calibration.effect import EFFECT_SOURCES, calibration_effect
from flockpipe.io import read_table
from flockpipe.jobs import job

sm = snakemake  # noqa: F821
with job(sm.log[0], sm.threads) as log:
    keys = [(str(t), int(n)) for t, n in sm.params.cases]
    runs = {
        source: {
            key: read_table(path, "metrics")
            for key, path in zip(keys, sm.input[source], strict=True)
        }
        for source in EFFECT_SOURCES
    }
    table = calibration_effect(runs, sm.params.k_start, sm.params.k)
    table.to_csv(sm.output[0], index=False)
    log.info("calibration closer on %d of %d", table["calibrated_closer"].sum(), len(table))
