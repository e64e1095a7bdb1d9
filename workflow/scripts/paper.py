# The paper's stages in one job: qvm.stages.paper.run_verification, run_speed (every speed), run_oat and
# gather_metrics, each writing its outputs as its own job did.
import sys

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821 (snakemake is injected)

from qvm.stages.paper import gather_metrics, run_oat, run_speed, run_verification  # noqa: E402

vehicle, params, out = snakemake.input.vehicle, snakemake.params, snakemake.output  # noqa: F821
parts = list(out.parts)  # verification, one per speed, OAT
simulation = params.simulation
run_verification(vehicle, params.verification, simulation["dt"], out.verification, parts[0])
for speed, series, metrics in zip(params.speeds, out.speeds, parts[1:-1], strict=True):
    run_speed(vehicle, params.road, speed, simulation, params.tire_models, series, metrics)
run_oat(vehicle, params.road, params.oat_speeds, simulation, out.oat, parts[-1])
gather_metrics(parts, out.metrics)
