# Overlay for the calibration ablations when no sub-uM run is at hand: uM-A with motor
# coefficient 1 and the nominal aggregated sigmas (sensing.aggregated), so that Table 1, the
# perturbation experiments and Table 2 need no sub-uM job. Only this key differs from
# config/config.yaml; docs/why-models-miss-calibration.md says which numbers come from it.
mma:
  calibrate: false
