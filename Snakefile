# qvm: the paper's quarter-vehicle study end to end, plus global Sobol sensitivity.
# Run: snakemake -j2   (config: config/config.yaml; results: results/<study>/)
# Every run with jobs for the study writes results/<study>/run.json (workflow/rules/tracking.smk).
# With the config key fleet: the study once per vehicle, and their comparison (workflow/rules/fleet.smk);
# with roads: the study once per road, and their comparison (workflow/rules/roads.smk).


configfile: "config/config.yaml"


if config.get("fleet"):

    include: "workflow/rules/fleet.smk"

    rule all:
        default_target: True
        input:
            FLEET_OUTPUTS,

    # Snakemake calls the main Snakefile's handlers only: these call each vehicle's
    # (workflow/rules/tracking.smk in its module), so each vehicle's study gets its manifest
    onstart:
        for study in FLEET_STUDIES:
            study.tracking_start()

    onsuccess:
        for study in FLEET_STUDIES:
            study.tracking_finish(succeeded=True)

    onerror:
        for study in FLEET_STUDIES:
            study.tracking_finish(succeeded=False)

elif config.get("roads"):

    include: "workflow/rules/roads.smk"

    rule all:
        default_target: True
        input:
            ROADS_OUTPUTS,

    # as for a fleet: each road's study gets its manifest from its module's handlers
    onstart:
        for study in ROADS_STUDIES:
            study.tracking_start()

    onsuccess:
        for study in ROADS_STUDIES:
            study.tracking_finish(succeeded=True)

    onerror:
        for study in ROADS_STUDIES:
            study.tracking_finish(succeeded=False)

else:

    include: "workflow/rules/common.smk"
    include: "workflow/rules/disk.smk"
    include: "workflow/rules/integrity.smk"
    include: "workflow/rules/paper.smk"
    include: "workflow/rules/sobol.smk"
    include: "workflow/rules/screening.smk"
    include: "workflow/rules/optimize.smk"
    include: "workflow/rules/report.smk"
    include: "workflow/rules/ride.smk"
    include: "workflow/rules/tracking.smk"

    rule all:
        default_target: True
        input:
            all_outputs(),
            RIDE_OUTPUTS,
            OPTIMIZE_OUTPUTS,

    onstart:
        tracking_start()

    onsuccess:
        tracking_finish(succeeded=True)

    onerror:
        tracking_finish(succeeded=False)
